# yaml-language-server: $schema=../tree.schema.json
description: >-
  High state GO_TO_ROOM (phase 2): load the world model, take the rooms with the most doors
  from the start (every tied one), and for each in turn drive there through its stack of
  doors and look for the object until it is found and PICO stands next to it.
root:
  type: Sequence
  name: Search for the object
  memory: true
  children:
    - {type: LoadWorldModel, name: Load the world model}
    - {type: PlanObjectSearch, name: Choose the deepest rooms}
    - type: Retry
      name: Search the tied rooms until found
      num_failures: 6
      child:
        type: Sequence
        name: Search the next room
        memory: true
        children:
          - {type: PlanDoorStackToRoom, name: Plan the doors to the next room}
          - include: go_to_object_room.yaml
          - include: stand_next_to_object.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 2}
