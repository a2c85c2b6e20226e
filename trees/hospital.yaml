# yaml-language-server: $schema=tree.schema.json
description: >-
  The hospital challenge in one run: explore every room depth-first (the door stack), and
  check its end against what the laser saw (where the drive toward the end left walls
  beside the start to the drive back, first drive back counting their doors and explore
  the rooms behind them, as the return does: short hallways); when the door stack cannot go on (its
  exploration fails, e.g. walls_unseen on an open bay or clutter) or its rooms do not hold
  every wall the laser mapped (a room never entered), hand over to the occupancy grid's
  frontier exploration from where PICO stands (a fallback after the door stack's phase
  fails: hospital/explore_handover.yaml) and go on the grid's way (its return and search;
  the grid maps from the hand-over on); else return to the start and park backwards, then
  find the object that appears in the room with the most doors from the start and stand
  next to it (a room the door stack entered and gave up is looked at again once, and
  named at the end if still unexplored), localising all along; give up after 10 minutes
  or 30 s without progress.
mission: hospital
map: ../maps/hospital.yaml
time_limit_s: 600
tick_hz: 10
safety: {distance_m: 0.15}
root:
  type: MissionGuard
  name: Hospital within the rules
  no_progress_s: 30
  child:
    type: Parallel
    name: Localise while on the mission
    policy: success_on_one
    children:
      - {type: Localise, name: Localise}
      - {type: TrackRoom, name: Track the room}
      - {type: MapOccupancyOnceHandedOver, name: Map what the laser sees once on the grid}
      - type: Sequence
        name: Hospital
        memory: true
        children:
          - {type: SetPhase, name: Phase explore hospital, phase: explore hospital}
          - type: Selector
            name: Explore by the door stack, or hand over to the grid
            memory: true
            children:
              - type: Sequence
                name: By the door stack
                memory: true
                children:
                  - include: hospital/explore_watched.yaml
                  - type: Selector
                    name: Every wall seen in a room, or count the doors beside the start first
                    memory: true
                    children:
                      - {type: IsEverySeenWallInARoom, name: "Every wall seen in a room?"}
                      - type: Sequence
                        name: Drive back counting the doors beside the start, then check again
                        memory: true
                        children:
                          - type: Inverter
                            name: Walls beside the start left to the drive back
                            child: {type: IsBesideStartSeen, name: "Walls beside the start seen already?"}
                          - include: hospital/go_to_start.yaml
                          - {type: IsEverySeenWallInARoom, name: "Every wall seen in a room now?"}
              - include: hospital/explore_handover.yaml
          - {type: SetPhase, name: Phase return to init, phase: return to init}
          - type: Selector
            name: Return the way it explored
            memory: true
            children:
              - type: Sequence
                name: On the grid
                memory: true
                children:
                  - {type: IsHandedOverToGrid, name: "Handed over to the grid?"}
                  - include: hospital/return_grid.yaml
              - type: Sequence
                name: By the door stack
                memory: true
                children:
                  - type: Inverter
                    name: Not on the grid
                    child: {type: IsHandedOverToGrid, name: "Handed over to the grid then?"}
                  - include: hospital/return.yaml
          - {type: SetPhase, name: Phase go to room, phase: go to room}
          - type: Selector
            name: Search the way it explored
            memory: true
            children:
              - type: Sequence
                name: On the grid
                memory: true
                children:
                  - {type: IsHandedOverToGrid, name: "Searching on the grid?"}
                  - include: hospital/search_grid.yaml
              - type: Sequence
                name: By the door stack
                memory: true
                children:
                  - type: Inverter
                    name: Not on the grid
                    child: {type: IsHandedOverToGrid, name: "Searching on the grid then?"}
                  - include: hospital/search.yaml
                  - {type: AreAllRoomsExplored, name: "No room given up?"}
