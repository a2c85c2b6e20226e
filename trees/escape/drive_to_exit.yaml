# yaml-language-server: $schema=../tree.schema.json
description: >-
  Drive to a point before the exit's centre, facing out, re-detecting the exit and going
  around what stands in the way, and pass it at speed into the corridor (on the last metre
  pursuing the axis point 0.5 m ahead, not braking to the point); when that fails, count it against the exit (a gap that
  leads nowhere is given up at once, a blocked one after three tries), back off when blocked
  and start over.
root:
  type: Selector
  name: Reach the mouth or give the exit up
  memory: true
  children:
    - {type: DriveToExit, name: Drive to the exit mouth, offset_m: 0.5, lateral_m: 0.08, through: true}
    - type: SuccessIsFailure
      name: Then start over
      child:
        type: Sequence
        name: Give the way up
        memory: true
        children:
          - {type: GiveUpExit, name: Count the failure against the exit}
          - type: Selector
            name: Back off unless it was no exit
            memory: true
            children:
              - {type: HasFailedBecause, name: "No exit?", reasons: [not_an_exit]}
              - {type: BackOff, name: Back off the way we came, distance_m: 0.3, passage: true}
