# yaml-language-server: $schema=tree.schema.json
description: >-
  hospital.yaml with the team's 2018 room routine (2018/explore_room.yaml: stand, 10 scans, half
  turn, 10 scans), the seed design; the same file but for its includes.
  The hospital challenge in one run: explore every room depth-first, return to the start and
  park backwards, then find the object that appears in the room with the most doors from the
  start and stand next to it, localising all along; give up after 10 minutes or 30 s without
  progress.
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
      - type: Sequence
        name: Hospital
        memory: true
        children:
          - {type: SetPhase, name: Phase explore hospital, phase: explore hospital}
          - include: hospital/2018/explore.yaml
          - {type: SetPhase, name: Phase return to init, phase: return to init}
          - include: hospital/2018/return.yaml
          - {type: SetPhase, name: Phase go to room, phase: go to room}
          - include: hospital/search.yaml
          - {type: AreAllRoomsExplored, name: "No room given up?"}
