# yaml-language-server: $schema=map.schema.json
name: escape-room-crooked
description: >-
  A four-sided room with slightly crooked walls and one corner far from square; its 0.7 m
  exit corridor leaves the crooked north wall at right angles to it.
mission: escape_room
start: {x: 3.2, y: 1.2, yaw: -2.0}
walls:
  # the room: south wall 1.7 deg off, east wall leaning 8.5 deg (a non-right corner), north
  # wall 3.8 deg off; the exit gap lies in the north wall
  - [[2.145, 4.036], [0.1, 3.9], [0.0, 0.0], [5.2, 0.15], [4.6, 4.2], [2.844, 4.083]]
  # the corridor, perpendicular to the north wall, 4.3 m long and open at its far end
  - [[2.145, 4.036], [1.859, 8.327]]
  - [[2.844, 4.083], [2.558, 8.373]]
annotations:
  finish_line: [[1.906, 7.628], [2.604, 7.675]]
