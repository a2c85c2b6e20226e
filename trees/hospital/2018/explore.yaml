# yaml-language-server: $schema=../../tree.schema.json
description: >-
  hospital/explore.yaml with the team's 2018 room routine (2018/explore_room.yaml: stand, 10 scans, half
  turn, 10 scans), the seed design; the same file but for its includes.
  High state EXPLORE_HOSPITAL: start the world model, drive the corridor counting its doors,
  then take the doors off the stack depth-first (back out until in the room of the next
  door, go to it, go inside, explore the room and push its new doors; a room whose
  exploration fails is come back to once, after the other doors) until the stack is
  empty, and back out to the hallway; the world model is saved whenever PICO is back in the
  hallway.
root:
  type: Sequence
  name: Explore the hospital
  memory: true
  children:
    - {type: StartWorldModel, name: Start the world model}
    - include: ../explore_corridor.yaml
    - {type: SaveWorldModel, name: Save the world model after the corridor}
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
                      - include: ../go_to_next_room.yaml
                      - include: ../go_inside_room.yaml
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
              - type: Selector
                name: Explore the room, or come back to it last
                memory: true
                children:
                  - include: explore_room.yaml
                  - type: SuccessIsFailure
                    name: Then visit another door
                    child: {type: RevisitRoomLast, name: Give the room up for now}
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
