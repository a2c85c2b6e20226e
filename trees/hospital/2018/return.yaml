# yaml-language-server: $schema=../../tree.schema.json
description: >-
  hospital/return.yaml with the team's 2018 room routine (2018/explore_room.yaml: stand, 10 scans, half
  turn, 10 scans), the seed design; the same file but for its includes.
  High state RETURN_TO_INIT: back out to the hallway if needed, drive to the start (exploring
  any door seen on the way back), park backwards against the parking wall and save the world
  model (the end of phase 1).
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
          - type: Sequence
            name: Back out one room
            memory: true
            children:
              - include: exit_to_previous_room.yaml
              - {type: IsInHallway, name: "Now in the hallway?"}
    - include: go_to_start.yaml
    - include: ../park.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 1}
