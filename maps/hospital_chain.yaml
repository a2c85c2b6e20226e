# yaml-language-server: $schema=map.schema.json
name: hospital-chain
description: >-
  A hospital with a chain of nested rooms: hallway -> A -> B -> E (three doors deep), plus
  rooms C and D off a 9 m hallway 1.3 m wide; door widths 0.6 m to 1.1 m.
mission: hospital
# PICO starts 0.7 m before the parking wall (x = 0), turned 0.4 rad to the right.
start: {x: 0.7, y: 0.2, yaw: -0.4}
walls:
  # hallway: x 0..9, y -0.65..0.65
  - [[0.0, -0.65], [0.0, 0.65]]                  # parking wall
  - [[9.0, -0.65], [9.0, 0.65]]                  # end wall
  - [[0.0, 0.65], [1.5, 0.65]]                   # north wall; doors of A (1.5..2.2), D (7.0..7.6)
  - [[2.2, 0.65], [7.0, 0.65]]
  - [[7.6, 0.65], [9.0, 0.65]]
  - [[0.0, -0.65], [4.0, -0.65]]                 # south wall; door of C (4.0..5.1)
  - [[5.1, -0.65], [9.0, -0.65]]
  # room A (north): x 1..4, y 0.65..3.65; 0.9 m door to B at x 3.0..3.9 in its north wall
  - [[1.0, 0.65], [1.0, 3.65], [3.0, 3.65]]
  - [[3.9, 3.65], [4.0, 3.65], [4.0, 0.65]]
  # room B (behind A): x 1..4, y 3.65..6.0; 0.8 m door to E at y 4.8..5.6 in its east wall
  - [[1.0, 3.65], [1.0, 6.0], [4.0, 6.0], [4.0, 5.6]]
  - [[4.0, 4.8], [4.0, 3.65]]
  # room C (south): x 3..6, y -3.65..-0.65, door 1.1 m
  - [[3.0, -0.65], [3.0, -3.65], [6.0, -3.65], [6.0, -0.65]]
  # room D (north): x 5..8.5, y 0.65..4.0, door 0.6 m
  - [[5.0, 0.65], [5.0, 4.0], [8.5, 4.0], [8.5, 0.65]]
  # room E (behind B): x 4..8.5, y 4..6 (its south wall is D's north wall east of x = 5)
  - [[4.0, 4.0], [5.0, 4.0]]
  - [[4.0, 6.0], [8.5, 6.0], [8.5, 4.0]]
objects:
  - name: object
    circle: {center: [7.8, 5.2], radius: 0.15}
    appears: after_parking
annotations:
  corridor: [[0.0, -0.65], [9.0, -0.65], [9.0, 0.65], [0.0, 0.65]]
  rooms:
    - name: A
      polygon: [[1.0, 0.65], [4.0, 0.65], [4.0, 3.65], [1.0, 3.65]]
      doors: [[[1.5, 0.65], [2.2, 0.65]], [[3.0, 3.65], [3.9, 3.65]]]
    - name: B
      polygon: [[1.0, 3.65], [4.0, 3.65], [4.0, 6.0], [1.0, 6.0]]
      doors: [[[3.0, 3.65], [3.9, 3.65]], [[4.0, 4.8], [4.0, 5.6]]]
    - name: C
      polygon: [[3.0, -3.65], [6.0, -3.65], [6.0, -0.65], [3.0, -0.65]]
      doors: [[[4.0, -0.65], [5.1, -0.65]]]
    - name: D
      polygon: [[5.0, 0.65], [8.5, 0.65], [8.5, 4.0], [5.0, 4.0]]
      doors: [[[7.0, 0.65], [7.6, 0.65]]]
    - name: E
      polygon: [[4.0, 4.0], [8.5, 4.0], [8.5, 6.0], [4.0, 6.0]]
      doors: [[[4.0, 4.8], [4.0, 5.6]]]
  parking_wall: [[0.0, -0.65], [0.0, 0.65]]
  object_room: E
