# yaml-language-server: $schema=../tree.schema.json
description: >-
  High state GO_TO_ROOM (phase 2): load the world model, take the rooms with the most doors
  from the start (every tied one, then the others, deepest first), and for each in turn
  drive there on the saved grid (around the clutter, re-planning when blocked; when the way
  stays blocked, from as near as it got) and look for the object (what was not there in
  phase 1), turning about, then from the point of the room that sees most of what clutter
  hid (from as near it as PICO got: the object, not there in phase 1, may stand on the way),
  until it is found and PICO stands next to it (when clutter stands between, around it on the
  grid to where the straight drive up to the object is clear) and sees it again from there
  (else the candidate is given up and the search goes on). Beside each room's search,
  WatchStanding fails once PICO has stood 20 s (moved less than the mission guard's 0.1 m:
  a turn or a look that never ends), and again every 5 s while it still stands: then back
  off from the nearest thing and search the next candidate, well before the guard's 30 s.
  At the end, a room of the world model that a wall it holds parts in two (two rooms
  through a doorway the segmentation did not cut, counted as one) fails the mission
  (rooms_unseen): no success with a room never told apart.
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
        type: Selector
        name: Search the next room, or recover from standing
        memory: true
        children:
          - type: Parallel
            name: Search the next room, watched
            policy: success_on_one
            children:
                - type: Sequence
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
                                          - {type: BackOffOnGrid, name: Back off from the nearest thing}
                                      - {type: HasFailedBecause, name: "Clutter on the path?", reasons: [path_blocked, pose_lost]}
                                  - {type: PlanPathTo, name: Plan to the room again, to: search_room}
                                  - {type: FollowPath, name: Drive on into the room, stop: false}
                    - type: Sequence
                      name: Stand next to the object
                      memory: true
                      children:
                        - type: Selector
                          name: Find the object
                          memory: true
                          children:
                            - {type: FindObject, name: Look for the object}
                            - type: Sequence
                              name: Turn and look again
                              memory: true
                              children:
                                - {type: TurnInPlace, name: Turn about 180 deg, angle_deg: 180}
                                - {type: FindObject, name: Look for the object again}
                            - type: Sequence
                              name: Look from where clutter hid the floor
                              memory: true
                              children:
                                - {type: PlanPathTo, name: Plan to another view of the room, to: another_view}
                                - type: FailureIsSuccess
                                  name: Look from as near the other view as PICO got
                                  child: {type: FollowPath, name: Drive to the other view, stop: false}
                                - type: Selector
                                  name: Look there
                                  memory: true
                                  children:
                                    - {type: FindObject, name: Look for the object from there}
                                    - type: Sequence
                                      name: Turn and look from there
                                      memory: true
                                      children:
                                        - {type: TurnInPlace, name: Turn about 180 deg there, angle_deg: 180}
                                        - {type: FindObject, name: Look for the object there again}
                        - type: Selector
                          name: Drive next to the object, around what stands in the way
                          memory: true
                          children:
                            - {type: StandNextToObject, name: Drive next to the object}
                            - type: Retry
                              name: Around what stands in the way
                              num_failures: 3
                              child:
                                type: Sequence
                                name: Drive around to it and up to it
                                memory: true
                                children:
                                  - {type: PlanPathToObject, name: Plan to a clear way up to the object}
                                  - type: FailureIsSuccess
                                    name: Drive up from as near as PICO got
                                    child: {type: FollowPath, name: Drive around to the object, stop: false}
                                  - {type: StandNextToObject, name: Drive next to the object from there}
                        - {type: ConfirmObject, name: See it again from next to it}
                        - {type: Stop, name: Stop next to the object}
                        - {type: Say, name: Announce the object, text: "I found the object!"}
                - {type: WatchStanding, name: "PICO moving in the search?", standing_s: 20.0}
          - type: SuccessIsFailure
            name: Then search the next
            child:
              type: Sequence
              name: Recover from standing in the search
              memory: true
              children:
                - {type: HasFailedBecause, name: "Stood too long in the search?", reasons: [standing]}
                - type: FailureIsSuccess
                  name: Search on even when wedged
                  child: {type: BackOffOnGrid, name: Back off from where PICO stood in the search}
    - {type: SaveWorldModel, name: Save the world model at the end of phase 2}
    - {type: IsEveryRoomOneRoom, name: "Every room one room, none parted by a wall?"}
