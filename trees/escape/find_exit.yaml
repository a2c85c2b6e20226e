# yaml-language-server: $schema=../tree.schema.json
description: >-
  Keep the exit already found unless it was given up; else look for one, and keep looking
  while searching: turn 180 degrees, then drive a quarter of the way toward the furthest
  point not yet searched, and repeat.
root:
  type: Selector
  name: Know or find the exit
  memory: true
  children:
    - {type: IsExitKnown, name: "Exit known?"}
    - type: Retry
      name: Until the exit is seen
      num_failures: 30
      child:
        type: Selector
        name: Look for the exit while searching
        memory: false
        children:
          - {type: IsExitVisible, name: "Exit in view?"}
          - type: SuccessIsFailure
            name: A search round that saw no exit
            child:
              type: Sequence
              name: Turn around, then move toward open space
              memory: true
              children:
                - {type: TurnBy, name: Turn 180 deg, angle_deg: 180}
                - {type: DriveTowardFurthestPoint, name: Quarter way to furthest point, fraction: 0.25}
