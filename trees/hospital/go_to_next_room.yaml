# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state GO_TO_NEXT_ROOM: drive to the point in front of the next door (top of the door
  stack), facing it, handing over on the move; re-plan when blocked, re-localise when the pose is lost.
root:
  type: Retry
  name: Re-plan when blocked
  num_failures: 3
  child:
    type: Selector
    name: Drive or recover
    memory: true
    children:
      - type: Sequence
        name: To the front of the next door
        memory: true
        children:
          - {type: PlanRoute, name: Plan to the front of the next door, to: front_of_next_door}
          - {type: FollowRoute, name: Drive to the front of the next door, stop: false}
      - type: SuccessIsFailure
        name: Then plan again
        child:
          type: Selector
          name: Recover
          memory: true
          children:
            - type: Sequence
              name: Re-localise
              memory: true
              children:
                - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                - {type: Relocalise, name: Re-localise}
            - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
