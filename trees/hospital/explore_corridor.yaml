description: >-
  Low state EXPLORE_CORRIDOR: look behind the start (the parking wall and any door beside it),
  measure the hallway, drive along its centre line to its end counting its doors, and push
  them on the door stack (nearest on top).
root:
  type: Sequence
  name: Explore the corridor
  memory: true
  children:
    - {type: TurnBy, name: Turn to the parking wall, angle_deg: 180}
    - {type: AverageFeatures, name: Look behind the start, scans: 10}
    - {type: TurnBy, name: Turn back down the hallway, angle_deg: 180}
    - {type: MeasureHallway, name: Measure the hallway}
    - type: Retry
      name: Re-localise when lost
      num_failures: 3
      child:
        type: Selector
        name: Drive or recover
        memory: true
        children:
          - {type: ExploreCorridor, name: Drive to the end counting doors}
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
