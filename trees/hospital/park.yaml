# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state PARKING: drive to 0.3 m before the parking wall, turn around, reverse blind and
  slowly until the control effort rises without movement, stop and say "I am parked!"; when
  the reversing is held back (or finds no wall), turn back to the wall and try again.
root:
  type: Sequence
  name: Park backwards
  memory: true
  children:
    - type: Retry
      name: Try again if the reversing fails
      num_failures: 2
      child:
        type: Selector
        name: Park or turn back
        memory: true
        children:
          - type: Sequence
            name: Reverse against the wall
            memory: true
            children:
              - {type: ApproachWall, name: To 0.3 m before the wall, clearance_m: 0.3}
              - {type: TurnInPlace, name: Turn around, angle_deg: 180}
              - {type: ReverseUntilContact, name: Reverse until touching the wall}
          - type: SuccessIsFailure
            name: Then try again
            child:
              type: Sequence
              name: Turn back to the wall
              memory: true
              children:
                - {type: HasFailedBecause, name: "Reversing failed?", reasons: [parking_failed]}
                - {type: TurnInPlace, name: Turn back to the wall, angle_deg: 180}
    - {type: Stop, name: Stop at the wall}
    - {type: Say, name: Announce parking, text: "I am parked!"}
