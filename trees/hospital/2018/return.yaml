# yaml-language-server: $schema=../../tree.schema.json
description: >-
  hospital/return.yaml with the team's 2018 room routine (2018/explore_room.yaml: stand, 10 scans, half
  turn, 10 scans), the seed design; the same file but for its includes.
  High state RETURN_TO_INIT: back out to the hallway if needed, drive to the start (exploring
  any door seen on the way back), park backwards against the parking wall and save the world
  model (the end of phase 1). Backing out and the drive to the start are watched
  (WatchStanding: PICO stood 15 s, moved less than the mission guard's 0.1 m, whatever the
  moves report): standing, back off from the nearest thing and go on (backing out again, or
  the drive to the start afresh, once, unwatched: the tree's depth limit).
root:
  type: Sequence
  name: Return to the start and park
  memory: true
  children:
    - type: Retry
      name: Back out to the hallway
      num_failures: 6
      child:
        type: Selector
        name: In the hallway
        memory: true
        children:
          - {type: IsInHallway, name: "In the hallway?"}
          - type: Parallel
            name: Back out one room, watched
            policy: success_on_one
            children:
              - type: Sequence
                name: Back out one room
                memory: true
                children:
                  - include: exit_to_previous_room.yaml
                  - {type: IsInHallway, name: "Now in the hallway?"}
              - {type: WatchStanding, name: "PICO moving while backing out?"}
          - type: SuccessIsFailure
            name: Then back out again
            child:
              type: Sequence
              name: Back off after standing
              memory: true
              children:
                - {type: HasFailedBecause, name: "Stood backing out?", reasons: [standing]}
                - type: FailureIsSuccess
                  name: Back out again even when wedged
                  child: {type: BackOffOnGrid, name: Back off from where PICO stood backing out}
    - type: Selector
      name: To the start, or again after standing
      memory: true
      children:
        - type: Parallel
          name: To the start, watched
          policy: success_on_one
          children:
            - include: go_to_start.yaml
            - {type: WatchStanding, name: "PICO moving on the way to the start?"}
        - type: Sequence
          name: Back off after standing, and to the start again
          memory: true
          children:
            - {type: HasFailedBecause, name: "Stood on the way?", reasons: [standing]}
            - type: FailureIsSuccess
              name: Drive on even when wedged
              child: {type: BackOffOnGrid, name: Back off from where PICO stood on the way}
            - include: go_to_start.yaml
    - include: ../park.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 1}
