name: emc-2019-finalmap
description: >-
  The EMC 2019 hospital (JSON, walls 0.2 m thick) started in its hallway: three rooms on
  its west side in a loop (the middle one reached only through the other two), an open
  bay off its north-east end with a room behind it, cabinets along the walls; the object
  is in the middle room, two doors from the start.
mission: hospital
emc_json: finalmap.json  # the test copies it here from ../shared/data/emc
start: {x: 3.5, y: 0.6, yaw: 1.5708}
objects:
  - name: object
    circle: {center: [1.2, 3.1], radius: 0.15}
    appears: after_parking
annotations:
  corridor: [[2.7, 0.0], [4.3, 0.0], [4.3, 6.4], [2.7, 6.4]]
  rooms:
    - name: BL
      polygon: [[0.0, 0.0], [2.5, 0.0], [2.5, 2.0], [0.0, 2.0]]
      doors: [[[2.6, 1.2], [2.6, 2.0]], [[0.8, 2.1], [1.7, 2.1]]]
    - name: ML
      polygon: [[0.0, 2.2], [2.5, 2.2], [2.5, 4.0], [0.0, 4.0]]
      doors: [[[0.8, 2.1], [1.7, 2.1]], [[0.8, 4.1], [1.7, 4.1]]]
    - name: TL
      polygon: [[0.0, 4.2], [2.5, 4.2], [2.5, 6.4], [0.0, 6.4]]
      doors: [[[0.8, 4.1], [1.7, 4.1]], [[2.6, 5.2], [2.6, 6.0]]]
    - name: Bay
      polygon: [[4.3, 4.6], [6.7, 4.6], [6.7, 6.4], [4.3, 6.4]]
      doors: [[[4.3, 4.6], [4.3, 6.4]], [[5.1, 4.5], [5.9, 4.5]]]
    - name: R
      polygon: [[4.5, 2.0], [6.7, 2.0], [6.7, 4.4], [4.5, 4.4]]
      doors: [[[5.1, 4.5], [5.9, 4.5]]]
  parking_wall: [[2.7, 0.0], [4.3, 0.0]]
  object_room: ML
