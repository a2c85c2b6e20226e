# yaml-language-server: $schema=tree.schema.json
description: >-
  Escape the room: find the exit, drive to its mouth, follow the corridor out in its centre,
  then stop and say so; give up after 5 minutes or 30 s without progress.
mission: escape_room
map: ../maps/escape_room.yaml
time_limit_s: 300
tick_hz: 10
safety: {distance_m: 0.15}
root:
  type: MissionGuard
  name: Escape within the rules
  no_progress_s: 30
  child:
    type: Retry
    name: Start over if the way out is lost
    num_failures: 5
    child:
      type: Sequence
      name: Escape
      memory: true
      children:
        - {type: SetPhase, name: Phase find exit, phase: find exit}
        - include: escape/find_exit.yaml
        - {type: SetPhase, name: Phase drive to exit, phase: drive to exit}
        - include: escape/drive_to_exit.yaml
        - {type: SetPhase, name: Phase follow corridor, phase: follow corridor}
        - include: escape/follow_corridor.yaml
        - {type: Stop, name: Stop outside}
        - {type: Say, name: Announce, text: "I escaped!"}
