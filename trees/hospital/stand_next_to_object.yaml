# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state STAND_NEXT_TO_OBJECT: look for the object in the room (turning about 180 degrees
  if it is not in view), drive next to it at the safety distance, see it again from there
  (else the candidate is given up: this room's search fails), stop and say "I found the
  object!".
root:
  type: Sequence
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
    - {type: StandNextToObject, name: Drive next to the object}
    - {type: ConfirmObject, name: See it again from next to it}
    - {type: Stop, name: Stop next to the object}
    - {type: Say, name: Announce the object, text: "I found the object!"}
