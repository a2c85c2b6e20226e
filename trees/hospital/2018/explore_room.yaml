# yaml-language-server: $schema=../../tree.schema.json
description: >-
  Low state EXPLORE_ROOM as the team designed it in 2018 (the seed design; the default
  tree gathers while moving, ../explore_room.yaml): measure the room on entering, drive to
  the point nearest the door
  from which all its walls are seen well (the centre at most), facing a diagonal of the room;
  stand still and average 10 scans, turn about 180 degrees and average 10 more; put its
  corners and new doors in the world model and push the doors still to explore.
root:
  type: Sequence
  name: Explore the room
  memory: true
  children:
    - type: Retry
      name: Measure it from the next scans if this one does not show every wall
      num_failures: 5
      child: {type: MeasureRoom, name: Measure the room}
    - {type: PlanRoute, name: Plan to the scan point, to: scan_point}
    - {type: FollowRoute, name: Drive to the scan point}
    - {type: AverageFeatures, name: Average 10 scans, scans: 10}
    - {type: TurnInPlace, name: Turn about 180 deg, angle_deg: 180}
    - {type: AverageFeatures, name: Average 10 more scans, scans: 10, append: true}
    - {type: AddRoomToWorldModel, name: Put the room in the world model}
    - {type: PushRoomDoors, name: Push the room's new doors}
