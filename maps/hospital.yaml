# yaml-language-server: $schema=map.schema.json
name: hospital-default
description: >-
  A 2018-style hospital: an 11 m hallway 1.4 m wide with five rooms on both sides; room E is
  reached only through room D, so it is the deepest room and holds the object after parking.
mission: hospital
# PICO starts 0.6 m in front of the parking wall (x = 0), facing down the hallway.
start: {x: 0.6, y: 0.0, yaw: 0.0}
walls:
  # hallway: x 0..11, y -0.7..0.7; doors in its side walls are plain gaps
  - [[0.0, -0.7], [0.0, 0.7]]                    # parking wall, behind the start
  - [[11.0, -0.7], [11.0, 0.7]]                  # end wall
  - [[0.0, 0.7], [2.5, 0.7]]                     # north wall, west of room A's door
  - [[3.3, 0.7], [5.5, 0.7]]                     #   between the doors of A and B
  - [[6.4, 0.7], [11.0, 0.7]]                    #   east of room B's door
  - [[0.0, -0.7], [4.6, -0.7]]                   # south wall, west of room C's door
  - [[5.4, -0.7], [8.6, -0.7]]                   #   between the doors of C and D
  - [[9.4, -0.7], [11.0, -0.7]]                  #   east of room D's door
  # room A (north): x 1.5..4.5, y 0.7..3.7, door 0.8 m at x 2.5..3.3
  - [[1.5, 0.7], [1.5, 3.7], [4.5, 3.7], [4.5, 0.7]]
  # room B (north): x 4.5..8.0, y 0.7..3.7, door 0.9 m at x 5.5..6.4 (shares x = 4.5 with A)
  - [[4.5, 3.7], [8.0, 3.7], [8.0, 0.7]]
  # room C (south): x 2.0..6.0, y -3.7..-0.7, door 0.8 m at x 4.6..5.4
  - [[2.0, -0.7], [2.0, -3.7], [6.0, -3.7], [6.0, -0.7]]
  # room D (south): x 6.0..10.0, y -3.7..-0.7, door 0.8 m at x 8.6..9.4 from the hallway and
  # a 0.8 m door at x 7.0..7.8 in its south wall into room E (shares x = 6 with C)
  - [[6.0, -3.7], [7.0, -3.7]]
  - [[7.8, -3.7], [10.0, -3.7], [10.0, -0.7]]
  # room E (nested behind D): x 6.0..10.0, y -6.2..-3.7
  - [[6.0, -3.7], [6.0, -6.2], [10.0, -6.2], [10.0, -3.7]]
objects:
  - name: object
    polygon: [[8.9, -5.6], [9.2, -5.6], [9.2, -5.3], [8.9, -5.3]]
    appears: after_parking
annotations:
  corridor: [[0.0, -0.7], [11.0, -0.7], [11.0, 0.7], [0.0, 0.7]]
  rooms:
    - name: A
      polygon: [[1.5, 0.7], [4.5, 0.7], [4.5, 3.7], [1.5, 3.7]]
      doors: [[[2.5, 0.7], [3.3, 0.7]]]
    - name: B
      polygon: [[4.5, 0.7], [8.0, 0.7], [8.0, 3.7], [4.5, 3.7]]
      doors: [[[5.5, 0.7], [6.4, 0.7]]]
    - name: C
      polygon: [[2.0, -3.7], [6.0, -3.7], [6.0, -0.7], [2.0, -0.7]]
      doors: [[[4.6, -0.7], [5.4, -0.7]]]
    - name: D
      polygon: [[6.0, -3.7], [10.0, -3.7], [10.0, -0.7], [6.0, -0.7]]
      doors: [[[8.6, -0.7], [9.4, -0.7]], [[7.0, -3.7], [7.8, -3.7]]]
    - name: E
      polygon: [[6.0, -6.2], [10.0, -6.2], [10.0, -3.7], [6.0, -3.7]]
      doors: [[[7.0, -3.7], [7.8, -3.7]]]
  parking_wall: [[0.0, -0.7], [0.0, 0.7]]
  object_room: E
