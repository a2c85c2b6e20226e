# yaml-language-server: $schema=../tree.schema.json
description: >-
  The door stack handing the exploration over to the occupancy grid, from where PICO
  stands: start the grid (the door stack's rooms forgotten, its mapped walls and measured
  hallway kept; handed over because PICO stood, back off from there first), explore until
  no reachable frontier is left (watched: explore_frontiers_watched.yaml), give the frontiers given up
  one more chance, then put the rooms, bays and doorways in the world model and save it;
  where the grid shows floor no room holds, look there again, at most three times. The
  grid's own exploration (explore_grid.yaml) after its start: it does not start the world
  model or measure the hallway again (PICO is no longer at the start).
root:
  type: Sequence
  name: Explore on the grid from here
  memory: true
  children:
    - {type: HandOverToGrid, name: Hand over to the grid}
    - type: FailureIsSuccess
      name: Back off first when handed over standing
      child:
        type: Sequence
        name: Back off from where the door stack stood
        memory: true
        children:
          - {type: HasFailedBecause, name: "Handed over standing?", reasons: [standing]}
          - {type: BackOffOnGrid, name: Back off from where PICO stood}
    - include: explore_frontiers_watched.yaml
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
            - include: explore_frontiers_watched.yaml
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
                    - include: explore_frontiers_watched.yaml
        - {type: SegmentRooms, name: Put the rooms and doorways in the world model at last}
    - {type: SaveWorldModel, name: Save the world model after exploring}
