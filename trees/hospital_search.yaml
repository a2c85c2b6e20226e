# yaml-language-server: $schema=tree.schema.json
description: >-
  Phase 2 of the hospital alone, as the challenge's second program: load the world model
  saved by phase 1 (--world-model FILE), drive to the room with the most doors from the start
  localising against its walls, find the object and stand next to it.
mission: hospital
map: ../maps/hospital.yaml
time_limit_s: 600
inputs: [world_model]     # the saved world model of phase 1: run with --world-model FILE
tick_hz: 10
safety: {distance_m: 0.15}
root:
  type: MissionGuard
  name: Find the object within the rules
  no_progress_s: 30
  child:
    type: Parallel
    name: Localise against the saved map while searching
    policy: success_on_one
    children:
      - {type: Localise, name: Localise on the saved walls, mapping: false}
      - {type: TrackRoom, name: Track the room}
      - type: Sequence
        name: Search
        memory: true
        children:
          - {type: SetPhase, name: Phase go to room, phase: go to room}
          - include: hospital/search.yaml
