# yaml-language-server: $schema=../tree.schema.json
description: >-
  High state RETURN_TO_INIT: drive on the occupancy grid (around the clutter) to the point
  1 m before the parking wall on the hallway's centre line, facing it, re-planning when
  blocked; the drive watched (WatchStanding: PICO stood 15 s, moved less than the mission
  guard's 0.1 m, whatever the drive reports), backing off and re-planning when it stands;
  park backwards against the parking wall and save the world model (the end of phase 1).
root:
  type: Sequence
  name: Return to the start and park
  memory: true
  children:
    - type: Retry
      name: Re-plan when blocked
      num_failures: 5
      child:
        type: Selector
        name: Drive or recover
        memory: true
        children:
          - type: Parallel
            name: To the parking approach, watched
            policy: success_on_one
            children:
              - type: Sequence
                name: To the parking approach
                memory: true
                children:
                  - {type: PlanPathTo, name: Plan to the parking approach, to: parking_approach}
                  - {type: FollowPath, name: Drive to the parking approach}
              - {type: WatchStanding, name: "PICO moving on the way back?"}
          - type: SuccessIsFailure
            name: Then plan again
            child:
              type: Selector
              name: Recover
              memory: true
              children:
                - type: Sequence
                  name: Back off when wedged
                  memory: true
                  children:
                    - {type: HasFailedBecause, name: "Blocked or stood?", reasons: [setpoint_blocked, standing]}
                    - {type: BackOffOnGrid, name: Back off from the nearest thing}
                - type: Sequence
                  name: Re-localise
                  memory: true
                  children:
                    - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                    - {type: Relocalise, name: Re-localise}
                - {type: HasFailedBecause, name: "Clutter on the path?", reasons: [path_blocked]}
    - include: park.yaml
    - {type: SaveWorldModel, name: Save the world model at the end of phase 1}
