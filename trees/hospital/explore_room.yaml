description: >-
  Low state EXPLORE_ROOM: measure the room on entering, drive to its centre, stand still and
  average 10 scans, turn about 180 degrees and average 10 more; put its corners and new doors
  in the world model and push the doors still to explore.
root:
  type: Sequence
  name: Explore the room
  memory: true
  children:
    - {type: MeasureRoom, name: Measure the room}
    - {type: PlanRoute, name: Plan to the room centre, to: room_centre}
    - {type: FollowRoute, name: Drive to the room centre}
    - {type: AverageFeatures, name: Average 10 scans, scans: 10}
    - {type: TurnBy, name: Turn about 180 deg, angle_deg: 180}
    - {type: AverageFeatures, name: Average 10 more scans, scans: 10, append: true}
    - {type: AddRoomToWorldModel, name: Put the room in the world model}
    - {type: PushRoomDoors, name: Push the room's new doors}
