description: >-
  Back out room by room (EXIT_TO_PREV_ROOM) until PICO is in the hallway.
root:
  type: Retry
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
