# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state GO_TO_ROOM: pass the doors of the route one by one off the door stack (to the
  front of the next door, through it) until the stack is empty: PICO is in the room.
root:
  type: Retry
  name: Until the door stack is empty (at most 12 doors)
  num_failures: 12
  child:
    type: Selector
    name: There or pass the next door
    memory: true
    children:
      - {type: IsDoorStackEmpty, name: "No door left to pass?"}
      - type: Sequence
        name: Pass the next door
        memory: true
        children:
          - include: go_to_next_room.yaml
          - include: go_inside_room.yaml
          - {type: IsDoorStackEmpty, name: "No door left now?"}
