# yaml-language-server: $schema=map.schema.json
name: escape-room-narrow
description: >-
  A 4 x 4.5 m room whose exit is a 0.5 m corridor, the narrowest the rules allow: 5 cm to
  spare on each side of PICO.
mission: escape_room
start: {x: 1.0, y: 1.5, yaw: 0.0}
walls:
  - [[2.0, 4.5], [0.0, 4.5], [0.0, 0.0], [4.0, 0.0], [4.0, 4.5], [2.5, 4.5]]
  - [[2.0, 4.5], [2.0, 8.6]]
  - [[2.5, 4.5], [2.5, 8.6]]
annotations:
  finish_line: [[2.0, 8.0], [2.5, 8.0]]
