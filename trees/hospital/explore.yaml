description: >-
  High state EXPLORE_HOSPITAL: start the world model, drive the corridor counting its doors,
  then take the doors off the stack depth-first (back out until in the room of the next
  door, go to it, go inside, explore the room and push its new doors) until the stack is
  empty, and back out to the hallway; the world model is saved whenever PICO is back in the
  hallway.
root:
  type: Sequence
  name: Explore the hospital
  memory: true
  children:
    - {type: StartWorldModel, name: Start the world model}
    - include: explore_corridor.yaml
    - {type: SaveWorldModel, name: Save the world model after the corridor}
    - include: visit_doors.yaml
    - include: back_to_hallway.yaml
