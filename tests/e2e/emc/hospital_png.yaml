name: emc-2019-hospital-png
description: >-
  The EMC 2019 hospital heightmap (Hospital.png) started at the west end of its 2 m wide
  southern hallway: a room off it through a door, an open bay, a large room with two doors
  into the bay, a wall stub partly across the hallway, cabinets and tilted boxes; the
  object is in the large room.
mission: hospital
image: Hospital.png  # the test copies it here from ../shared/data/emc
start: {x: -0.9, y: -3.35, yaw: 0.0}
objects:
  - name: object
    circle: {center: [4.2, 0.6], radius: 0.15}
    appears: after_parking
annotations:
  corridor: [[-1.575, -4.35], [5.6, -4.35], [5.6, -2.35], [-1.575, -2.35]]
  rooms:
    - name: West
      polygon: [[-1.575, -2.35], [0.6, -2.35], [0.6, 0.675], [-1.575, 0.675]]
      doors: [[[-1.05, -2.35], [0.075, -2.35]]]
    - name: Bay
      polygon: [[0.6, -2.35], [2.575, -2.35], [2.575, 1.675], [0.6, 1.675]]
      doors: [[[0.6, -2.35], [2.575, -2.35]], [[2.575, -0.325], [2.575, 0.65]], [[2.575, -2.325], [2.575, -1.35]]]
    - name: East
      polygon: [[2.575, -2.35], [5.6, -2.35], [5.6, 1.675], [2.575, 1.675]]
      doors: [[[3.1, -2.35], [4.075, -2.35]], [[2.575, -0.325], [2.575, 0.65]], [[2.575, -2.325], [2.575, -1.35]]]
  parking_wall: [[-1.575, -4.35], [-1.575, -2.35]]
  object_room: East
