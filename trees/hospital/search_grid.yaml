# yaml-language-server: $schema=../tree.schema.json
description: >-
  High state GO_TO_ROOM (phase 2): load the world model, take the rooms with the most doors
  from the start (every tied one, then the others, deepest first), and for each in turn
  drive there on the saved grid (around the clutter, re-planning when blocked; when the way
  stays blocked, from as near as it got) and look for the object (what was not there in
  phase 1) until it is found and PICO stands next to it.
root:
  type: Sequence
  name: Search for the object
  memory: true
  children:
    - {type: LoadWorldModel, name: Load the world model}
    - {type: PlanObjectSearch, name: Choose the deepest rooms first, all_rooms: true}
    - type: Retry
      name: Search the next candidate until found
      num_failures: 12
      child:
        type: Sequence
        name: Search the next room
        memory: true
        children:
          - type: FailureIsSuccess
            name: Look from as near as PICO got
            child:
              type: Selector
              name: Drive there, re-planning when blocked
              memory: true
              children:
                  - type: Sequence
                    name: To the next room
                    memory: true
                    children:
                      - {type: PlanPathTo, name: Plan to the next room to search, to: next_search_room}
                      - {type: FollowPath, name: Drive into the room, stop: false}
                  - type: Retry
                    name: Re-plan when blocked
                    num_failures: 3
                    child:
                      type: Sequence
                      name: Recover and drive on
                      memory: true
                      children:
                        - type: Selector
                          name: Recover
                          memory: true
                          children:
                            - type: Sequence
                              name: Back off when wedged
                              memory: true
                              children:
                                - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
                                - {type: BackOff, name: Back off from the nearest thing}
                            - {type: HasFailedBecause, name: "Clutter on the path?", reasons: [path_blocked, pose_lost]}
                        - {type: PlanPathTo, name: Plan to the room again, to: search_room}
                        - {type: FollowPath, name: Drive on into the room, stop: false}
          - include: stand_next_to_object.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 2}
