# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state GO_TO_START: drive back along the hallway's centre line to 0.5 m before the
  parking wall, facing it, counting doors on the way (facing the parking wall PICO sees the
  doors beside and behind the start, which it could not see when it set off); unless both
  side walls from the parking wall to 1.8 m past the start were seen as wall or counted
  doors on the drives (IsBesideStartSeen), turn around there, average 10 scans and count
  the doors seen in the hallway's walls (a door beside the start, its near jamb in the
  laser's unseen rear as the corridor drive set off, passed by the drive back while it was
  still turning from the last room's door), and face the parking wall again; rooms behind
  new doors are explored before driving back again. The drive reads the side walls where
  each scan sees them (walls_as_seen, as the corridor drive).
root:
  type: Retry
  name: Until no door is left on the way back
  num_failures: 4
  child:
    type: Sequence
    name: Back to the start
    memory: true
    children:
      - type: Retry
        name: Re-localise when lost
        num_failures: 3
        child:
          type: Selector
          name: Drive or recover
          memory: true
          children:
            - type: ExploreCorridor
              name: Drive back to the start counting doors
              toward: start
              stop_m: 0.5
              watch_beside_start: true
              walls_as_seen: true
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
      - type: Selector
        name: Beside the start seen, or look along the hallway
        memory: true
        children:
          - {type: IsBesideStartSeen, name: "Walls beside the start seen?"}
          - type: Sequence
            name: Look along the hallway from beside the start
            memory: true
            children:
              - {type: TurnInPlace, name: Face along the hallway, angle_deg: 180}
              - {type: AverageFeatures, name: Average 10 scans beside the start, scans: 10}
              - {type: AddHallwayDoors, name: Count the doors beside the start}
              - {type: TurnInPlace, name: Face the parking wall again, angle_deg: 180}
      - {type: PushRoomDoors, name: Push the doors found on the way back}
      - type: Selector
        name: No door left, or explore and drive back again
        memory: true
        children:
          - {type: IsDoorStackEmpty, name: "No door found on the way back?"}
          - type: SuccessIsFailure
            name: Then drive back again
            child:
              type: Sequence
              name: Explore the rooms found on the way back
              memory: true
              children:
                - type: Retry
                  name: Until the door stack is empty (at most 30 visits)
                  num_failures: 30
                  child:
                    type: Selector
                    name: Done or visit the next door
                    memory: true
                    children:
                      - {type: IsDoorStackEmpty, name: "Door stack empty?"}
                      - type: Sequence
                        name: Visit the next door
                        memory: true
                        children:
                          - type: Retry
                            name: Back out until in the room of the next door
                            num_failures: 6
                            child:
                              type: Selector
                              name: In the room of the next door
                              memory: true
                              children:
                                - {type: IsInRoomOfNextDoor, name: "In the room of the next door?"}
                                - type: Sequence
                                  name: Back out one room
                                  memory: true
                                  children:
                                    - include: exit_to_previous_room.yaml
                                    - {type: IsInRoomOfNextDoor, name: "Now in the room of the next door?"}
                          - type: Selector
                            name: Go in, or give the door up
                            memory: true
                            children:
                              - type: Sequence
                                name: Go in
                                memory: true
                                children:
                                  - include: go_to_next_room.yaml
                                  - include: go_inside_room.yaml
                              - type: SuccessIsFailure
                                name: Then visit another
                                child:
                                  type: Sequence
                                  name: Give the door up
                                  memory: true
                                  children:
                                    - type: HasFailedBecause
                                      name: "Door missed or unreachable?"
                                      reasons: [door_missed, setpoint_blocked, no_route]
                                    - {type: DropNextDoor, name: Drop the next door}
                          - include: explore_room.yaml
                          - {type: IsDoorStackEmpty, name: "Door stack empty now?"}
                - type: Retry
                  name: Back out to the hallway
                  num_failures: 6
                  child:
                    type: Selector
                    name: In the hallway
                    memory: true
                    children:
                      - {type: IsInHallway, name: "In the hallway?"}
                      - type: Sequence
                        name: Back out one room
                        memory: true
                        children:
                          - include: exit_to_previous_room.yaml
                          - {type: IsInHallway, name: "Now in the hallway?"}
