# yaml-language-server: $schema=../tree.schema.json
description: >-
  Low state EXPLORE_ROOM, gathering while moving: measure the room on entering; from then on
  every scan from a known pose counts (its doors averaged in the world frame, a door kept once
  seen in 3 scans, and which places of the walls it saw well); drive to the point, chosen by
  visibility, from which the walls not seen well yet are seen at once (often where PICO is),
  turn only as far as the field of view needs to see them (not at all when the room is in
  view); put its corners and new doors in the world model and push the doors still to
  explore. The 2018 routine (stand, 10 scans, half turn, 10 scans) is explore_room_2018.yaml.
root:
  type: Sequence
  name: Explore the room
  memory: true
  children:
    - type: Retry
      name: Measure it from the next scans if this one does not show every wall
      num_failures: 5
      child: {type: MeasureRoom, name: Measure the room}
    - type: Parallel
      name: Gather every scan while looking
      policy: success_on_one
      children:
        - {type: GatherFeatures, name: Gather the doors and walls of every scan}
        - type: Sequence
          name: Look at what is not seen yet
          memory: true
          children:
            - {type: PlanRoute, name: Plan to the view point, to: view_point}
            - {type: FollowRoute, name: Drive to the view point, stop: false}
            - {type: TurnToView, name: Turn as far as the view needs}
    - {type: AddRoomToWorldModel, name: Put the room in the world model}
    - {type: PushRoomDoors, name: Push the room's new doors}
