# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state GO_INSIDE_ROOM: drive square through the next door, centred on its jambs as they
  are seen, to 0.5 m behind it; re-scan the door when it is missed, re-localise when lost,
  back to its front when blocked.
root:
  type: Retry
  name: Recover and try again
  num_failures: 3
  child:
    type: Selector
    name: Go through or recover
    memory: true
    children:
      - {type: PassThroughDoor, name: Through the next door, door: next, stop: false}
      - type: SuccessIsFailure
        name: Then try again
        child:
          type: Selector
          name: Recover
          memory: true
          children:
            - type: Sequence
              name: Re-scan the door
              memory: true
              children:
                - {type: HasFailedBecause, name: "Door missed?", reasons: [door_missed]}
                - {type: RescanDoor, name: Re-scan the next door, door: next}
            - type: Sequence
              name: Re-localise
              memory: true
              children:
                - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                - {type: Relocalise, name: Re-localise}
            - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
