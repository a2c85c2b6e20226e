# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state EXPLORE_CORRIDOR: measure the hallway from the start, drive along its centre line
  toward its end counting its doors until 3.0 m before the end wall (by then every door up to
  the end has been in view, at most about 74 degrees off its normal, for several scans), and push
  them on the door stack (nearest on top).
root:
  type: Sequence
  name: Explore the corridor
  memory: true
  children:
    - {type: MeasureHallway, name: Measure the hallway}
    - type: Retry
      name: Re-localise when lost
      num_failures: 3
      child:
        type: Selector
        name: Drive or recover
        memory: true
        children:
          - {type: ExploreCorridor, name: Drive to the end counting doors, toward: end, stop_m: 3.0}
          - type: SuccessIsFailure
            name: Then drive on
            child:
              type: Selector
              name: Recover
              memory: true
              children:
                - type: Sequence
                  name: Re-localise
                  memory: true
                  children:
                    - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                    - {type: Relocalise, name: Re-localise}
                - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
    - {type: PushRoomDoors, name: Push the hallway's doors}
