# yaml-language-server: $schema=map.schema.json
name: escape-room-behind
description: >-
  A 5 x 4 m room with a 1.0 m exit in the wall behind the start, so PICO must turn around
  before it can see the way out.
mission: escape_room
start: {x: 3.8, y: 2.2, yaw: 0.0}
walls:
  - [[0.0, 2.6], [0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0], [0.0, 3.6]]
  - [[0.0, 2.6], [-4.4, 2.6]]
  - [[0.0, 3.6], [-4.4, 3.6]]
annotations:
  finish_line: [[-3.6, 2.6], [-3.6, 3.6]]
