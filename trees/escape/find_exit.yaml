# yaml-language-server: $schema=../tree.schema.json
description: >-
  Look for the exit; if none is seen, turn 180 degrees and look again; if still none, drive a
  quarter of the way toward the furthest point and repeat.
root:
  type: Retry
  name: Until the exit is seen
  num_failures: 30
  child:
    type: Selector
    name: Look for the exit
    memory: true
    children:
      - {type: IsExitVisible, name: "Exit in view?"}
      - type: Sequence
        name: Turn around and look
        memory: true
        children:
          - {type: TurnBy, name: Turn 180 deg, angle_deg: 180}
          - {type: IsExitVisible, name: "Exit in view after turning?"}
      - type: Sequence
        name: Move toward open space and look
        memory: true
        children:
          - {type: DriveTowardFurthestPoint, name: Quarter way to furthest point, fraction: 0.25}
          - {type: IsExitVisible, name: "Exit in view after moving?"}
