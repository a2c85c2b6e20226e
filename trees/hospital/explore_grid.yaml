# yaml-language-server: $schema=../tree.schema.json
description: >-
  High state EXPLORE_HOSPITAL: start the world model and measure the hallway at the start,
  explore the building on the occupancy grid until no reachable frontier is left (every
  room, bay and arm of the hallway seen, clutter and all), give the frontiers given up one
  more chance, and only then put the rooms, bays and doorways in the world model (each room
  once, however many doors lead into it) and save it; where the grid shows floor no room
  holds (or a room not seen whole), drive there, look all around, explore what appeared and
  segment again, at most three times; a room never seen fails the phase.
root:
  type: Sequence
  name: Explore the hospital
  memory: true
  children:
    - {type: StartWorldModel, name: Start the world model}
    - type: Retry
      name: Measure it from the next scans if this one does not show both walls
      num_failures: 5
      child: {type: MeasureHallway, name: Measure the hallway}
    - include: explore_frontiers.yaml
    - type: Selector
      name: Seen everything, or try the given-up frontiers again
      memory: true
      children:
        - {type: IsExplored, name: "Nothing left unseen, given-up frontiers included?", strict: true}
        - type: Sequence
          name: Try the given-up frontiers again
          memory: true
          children:
            - {type: ForgiveFrontiers, name: Forgive the given-up frontiers}
            - include: explore_frontiers.yaml
            - {type: IsExplored, name: "Nothing left unseen now?", strict: true}
    - type: Selector
      name: Rooms from the grid, or look again where the grid shows floor in no room
      memory: true
      children:
        - type: Retry
          name: Look again at most three times
          num_failures: 3
          child:
            type: Selector
            name: Segment, or look at the floor no room holds
            memory: true
            children:
              - {type: SegmentRooms, name: Put the rooms and doorways in the world model}
              - type: SuccessIsFailure
                name: Then segment again
                child:
                  type: Sequence
                  name: Look at the floor no room holds
                  memory: true
                  children:
                    - {type: HasFailedBecause, name: "Floor in no room?", reasons: [rooms_unseen]}
                    - {type: PlanPathTo, name: Plan to the floor no room holds, to: unclaimed_floor}
                    - type: FailureIsSuccess
                      name: Look from as near as PICO got
                      child: {type: FollowPath, name: Drive to the floor no room holds}
                    - {type: TurnInPlace, name: Look all around there, angle_deg: 360}
                    - include: explore_frontiers.yaml
        - {type: SegmentRooms, name: Put the rooms and doorways in the world model at last}
    - {type: SaveWorldModel, name: Save the world model after exploring}
