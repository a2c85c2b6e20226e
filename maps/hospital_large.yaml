# yaml-language-server: $schema=map.schema.json
name: hospital-large
description: >-
  A large hospital along +y: a 14 m hallway 1.5 m wide with six rooms, three on each side and
  door widths from 0.7 m to 1.5 m; room F is reached only through room E.
mission: hospital
# PICO starts 0.7 m in front of the parking wall (y = 0), about 0.37 rad off the axis.
start: {x: 0.0, y: 0.7, yaw: 1.2}
walls:
  # hallway: x -0.75..0.75, y 0..14
  - [[-0.75, 0.0], [0.75, 0.0]]                  # parking wall
  - [[-0.75, 14.0], [0.75, 14.0]]                # end wall
  - [[0.75, 0.0], [0.75, 2.0]]                   # east wall; doors of A, B, C
  - [[0.75, 3.2], [0.75, 6.0]]
  - [[0.75, 7.5], [0.75, 9.0]]
  - [[0.75, 9.8], [0.75, 14.0]]
  - [[-0.75, 0.0], [-0.75, 3.0]]                 # west wall; doors of D, E
  - [[-0.75, 3.9], [-0.75, 7.0]]
  - [[-0.75, 7.7], [-0.75, 14.0]]
  # east rooms: A (y 1..4, door 1.2 m), B (y 4..8, door 1.5 m), C (y 8..12, door 0.8 m)
  - [[0.75, 1.0], [4.5, 1.0], [4.5, 4.0], [0.75, 4.0]]
  - [[4.5, 4.0], [4.5, 8.0], [0.75, 8.0]]
  - [[4.5, 8.0], [4.5, 12.0], [0.75, 12.0]]
  # west rooms: D (y 2..6, door 0.9 m), E (y 6..11, door 0.7 m, 1.0 m door to F at y 9..10)
  - [[-0.75, 2.0], [-4.5, 2.0], [-4.5, 6.0], [-0.75, 6.0]]
  - [[-4.5, 6.0], [-4.5, 9.0]]
  - [[-4.5, 10.0], [-4.5, 11.0], [-0.75, 11.0]]
  # room F (behind E): x -7.5..-4.5, y 6..11
  - [[-4.5, 6.0], [-7.5, 6.0], [-7.5, 11.0], [-4.5, 11.0]]
objects:
  - name: object
    polygon: [[-7.0, 6.6], [-6.7, 6.6], [-6.7, 6.9], [-7.0, 6.9]]
    appears: after_parking
annotations:
  corridor: [[-0.75, 0.0], [0.75, 0.0], [0.75, 14.0], [-0.75, 14.0]]
  rooms:
    - name: A
      polygon: [[0.75, 1.0], [4.5, 1.0], [4.5, 4.0], [0.75, 4.0]]
      doors: [[[0.75, 2.0], [0.75, 3.2]]]
    - name: B
      polygon: [[0.75, 4.0], [4.5, 4.0], [4.5, 8.0], [0.75, 8.0]]
      doors: [[[0.75, 6.0], [0.75, 7.5]]]
    - name: C
      polygon: [[0.75, 8.0], [4.5, 8.0], [4.5, 12.0], [0.75, 12.0]]
      doors: [[[0.75, 9.0], [0.75, 9.8]]]
    - name: D
      polygon: [[-4.5, 2.0], [-0.75, 2.0], [-0.75, 6.0], [-4.5, 6.0]]
      doors: [[[-0.75, 3.0], [-0.75, 3.9]]]
    - name: E
      polygon: [[-4.5, 6.0], [-0.75, 6.0], [-0.75, 11.0], [-4.5, 11.0]]
      doors: [[[-0.75, 7.0], [-0.75, 7.7]], [[-4.5, 9.0], [-4.5, 10.0]]]
    - name: F
      polygon: [[-7.5, 6.0], [-4.5, 6.0], [-4.5, 11.0], [-7.5, 11.0]]
      doors: [[[-4.5, 9.0], [-4.5, 10.0]]]
  parking_wall: [[-0.75, 0.0], [0.75, 0.0]]
  object_room: F
