# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state EXIT_TO_PREV_ROOM: when PICO still stands just inside the entrance facing in
  (it has just looked into the room from there), back out through it the way it came, without
  turning round; else drive to the front of the room's entrance and out through it into the
  room it was entered from; save the world model when that is the hallway. (The 2018 tree's
  exit always turns round: 2018/exit_to_previous_room.yaml.)
root:
  type: Sequence
  name: Exit to the previous room
  memory: true
  children:
    - type: Selector
      name: Back out, or drive out
      memory: true
      children:
        - type: Sequence
          name: Back out the way PICO came in
          memory: true
          children:
            - {type: IsAtEntranceFacingIn, name: "At the entrance, facing in?"}
            - type: PassThroughDoor
              name: Back out through the entrance
              door: entrance
              backward: true
              stop: false
        - type: Sequence
          name: Drive out
          memory: true
          children:
            - type: Retry
              name: Re-plan when blocked
              num_failures: 3
              child:
                type: Selector
                name: Drive or recover
                memory: true
                children:
                  - type: Sequence
                    name: To the front of the entrance
                    memory: true
                    children:
                      - {type: PlanRoute, name: Plan to the front of the entrance, to: front_of_entrance}
                      - {type: FollowRoute, name: Drive to the front of the entrance, stop: false}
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
            - type: Retry
              name: Re-scan when missed
              num_failures: 3
              child:
                type: Selector
                name: Go out or recover
                memory: true
                children:
                  - {type: PassThroughDoor, name: Out through the entrance, door: entrance, stop: false}
                  - type: SuccessIsFailure
                    name: Then try again
                    child:
                      type: Selector
                      name: Recover
                      memory: true
                      children:
                        - type: Sequence
                          name: Re-scan the entrance
                          memory: true
                          children:
                            - {type: HasFailedBecause, name: "Door missed?", reasons: [door_missed]}
                            - {type: RescanDoor, name: Re-scan the entrance, door: entrance}
                        - type: Sequence
                          name: Re-localise
                          memory: true
                          children:
                            - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                            - {type: Relocalise, name: Re-localise}
                        - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
    - type: Selector
      name: Save when back in the hallway
      memory: true
      children:
        - type: Inverter
          name: Not in the hallway
          child: {type: IsInHallway, name: "Back in the hallway?"}
        - {type: SaveWorldModel, name: Save the world model in the hallway}
