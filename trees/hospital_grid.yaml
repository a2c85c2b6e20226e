# yaml-language-server: $schema=tree.schema.json
description: >-
  The hospital challenge in one run on an occupancy grid (issue 9; not yet the default, as
  it does not pass every 2018 map): explore until no frontier is left, around the clutter,
  cut the grid into rooms and bays, return and park backwards, then find the object in the
  room with the most doorways from the start; give up after 10 minutes or 30 s without
  progress.
mission: hospital
map: ../maps/hospital.yaml
time_limit_s: 600
tick_hz: 10
safety: {distance_m: 0.15, yield_s: 8.0}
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
      - {type: MapOccupancy, name: Map what the laser sees}
      - type: Sequence
        name: Hospital
        memory: true
        children:
          - {type: SetPhase, name: Phase explore hospital, phase: explore hospital}
          - include: hospital/explore_grid.yaml
          - {type: SetPhase, name: Phase return to init, phase: return to init}
          - include: hospital/return_grid.yaml
          - {type: SetPhase, name: Phase go to room, phase: go to room}
          - include: hospital/search_grid.yaml
