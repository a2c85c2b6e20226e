# yaml-language-server: $schema=map.schema.json
name: escape-room-default
description: >-
  A 5 x 4 m room with a 0.8 m exit corridor in its east wall; the finish line is 3.5 m in.
mission: escape_room
start: {x: 1.5, y: 1.2, yaw: 2.4}
walls:
  # the room, with the exit gap between y = 1.6 and y = 2.4 in the east wall (x = 5)
  - [[5.0, 1.6], [5.0, 0.0], [0.0, 0.0], [0.0, 4.0], [5.0, 4.0], [5.0, 2.4]]
  # the corridor walls, 4 m long; the corridor is open at its far end
  - [[5.0, 1.6], [9.0, 1.6]]
  - [[5.0, 2.4], [9.0, 2.4]]
annotations:
  finish_line: [[8.5, 1.6], [8.5, 2.4]]
