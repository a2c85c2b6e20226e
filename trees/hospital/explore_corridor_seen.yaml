# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state EXPLORE_CORRIDOR, stopping once nothing is left to see: measure the hallway from
  the start, drive along its centre line toward its end counting its doors, and stop (on the
  move) as soon as both side walls from the start to the end wall, and the end wall, have been
  seen as wall (points at most 0.3 m apart: no room for a 0.5 m door; a point counts only with
  both its neighbours in beam order on the wall within 0.15 m, so the real laser's mixed
  returns in a doorway seen at a grazing angle do not) or are doors counted in 3 scans, at
  the latest 3.0 m before the end wall; push the doors on the door stack nearest
  the end wall on top (visited from the far end back, wherever the drive stopped). The 2018
  tree drives to the fixed 3.0 m and pushes nearest PICO: explore_corridor.yaml. The drive
  also gathers which walls beside and behind the start it saw (watch_beside_start, for the
  drive back). Both drives read the side walls where each scan sees them (walls_as_seen: the
  localised pose drifts from the hallway measured at the start, 0.15 m 15 m down on
  generated hospital 8011). Reaching 3.0 m before the end wall with wall still unseen, the
  drive goes on to 1.0 m before it (drive_on_m); a stretch still unseen there fails
  walls_unseen, which no recovery takes: the mission fails saying so, never a success with
  a room perhaps missed.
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
          - type: ExploreCorridor
            name: Drive to the end counting doors
            toward: end
            stop_m: 3.0
            stop_when_seen: true
            watch_beside_start: true
            walls_as_seen: true
            drive_on_m: 1.0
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
    - {type: PushRoomDoors, name: Push the hallway's doors, nearest_to: hallway_end}
