description: >-
  Low state GO_TO_START: drive along the hallway to 1 m before the parking wall, facing it;
  re-plan when blocked, re-localise when the pose is lost.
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
        name: To the start
        memory: true
        children:
          - {type: PlanRoute, name: Plan to the parking approach, to: parking_approach}
          - {type: FollowRoute, name: Drive to the parking approach}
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
