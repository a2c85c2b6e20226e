# yaml-language-server: $schema=map.schema.json
name: hospital-small
description: >-
  A small hospital: a 7 m hallway 1.2 m wide with three rooms on both sides; room C sits
  behind room B through a narrow 0.5 m door and is the deepest room.
mission: hospital
# PICO starts 0.5 m before the parking wall (x = 0), turned 0.3 rad off the hallway's axis.
start: {x: 0.5, y: 0.0, yaw: 0.3}
walls:
  # hallway: x 0..7, y -0.6..0.6
  - [[0.0, -0.6], [0.0, 0.6]]                    # parking wall
  - [[7.0, -0.6], [7.0, 0.6]]                    # end wall
  - [[0.0, 0.6], [2.0, 0.6]]                     # north wall, door of A at x 2.0..2.6
  - [[2.6, 0.6], [7.0, 0.6]]
  - [[0.0, -0.6], [4.0, -0.6]]                   # south wall, door of B at x 4.0..5.0
  - [[5.0, -0.6], [7.0, -0.6]]
  # room A (north): x 1.0..3.5, y 0.6..3.0, door 0.6 m
  - [[1.0, 0.6], [1.0, 3.0], [3.5, 3.0], [3.5, 0.6]]
  # room B (south): x 2.5..6.0, y -3.2..-0.6, door 1.0 m; 0.5 m door to C at x 3.0..3.5
  - [[2.5, -0.6], [2.5, -3.2], [3.0, -3.2]]
  - [[3.5, -3.2], [6.0, -3.2], [6.0, -0.6]]
  # room C (behind B): x 2.5..6.0, y -5.2..-3.2
  - [[2.5, -3.2], [2.5, -5.2], [6.0, -5.2], [6.0, -3.2]]
objects:
  - name: object
    circle: {center: [5.3, -4.6], radius: 0.15}
    appears: after_parking
annotations:
  corridor: [[0.0, -0.6], [7.0, -0.6], [7.0, 0.6], [0.0, 0.6]]
  rooms:
    - name: A
      polygon: [[1.0, 0.6], [3.5, 0.6], [3.5, 3.0], [1.0, 3.0]]
      doors: [[[2.0, 0.6], [2.6, 0.6]]]
    - name: B
      polygon: [[2.5, -3.2], [6.0, -3.2], [6.0, -0.6], [2.5, -0.6]]
      doors: [[[4.0, -0.6], [5.0, -0.6]], [[3.0, -3.2], [3.5, -3.2]]]
    - name: C
      polygon: [[2.5, -5.2], [6.0, -5.2], [6.0, -3.2], [2.5, -3.2]]
      doors: [[[3.0, -3.2], [3.5, -3.2]]]
  parking_wall: [[0.0, -0.6], [0.0, 0.6]]
  object_room: C
