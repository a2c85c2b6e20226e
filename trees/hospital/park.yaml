description: >-
  Low state PARKING: drive to 0.3 m before the parking wall, turn around, reverse blind and
  slowly until the control effort rises without movement, stop and say "I am parked!".
root:
  type: Sequence
  name: Park backwards
  memory: true
  children:
    - {type: ApproachWall, name: To 0.3 m before the wall, clearance_m: 0.3}
    - {type: TurnInPlace, name: Turn around, angle_deg: 180}
    - {type: ReverseUntilContact, name: Reverse until touching the wall}
    - {type: Stop, name: Stop at the wall}
    - {type: Say, name: Announce parking, text: "I am parked!"}
