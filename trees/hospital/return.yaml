description: >-
  High state RETURN_TO_INIT: back out to the hallway if needed, drive to the start (exploring
  any door seen on the way back), park backwards against the parking wall and save the world
  model (the end of phase 1).
root:
  type: Sequence
  name: Return to the start and park
  memory: true
  children:
    - include: back_to_hallway.yaml
    - include: go_to_start.yaml
    - include: park.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 1}
