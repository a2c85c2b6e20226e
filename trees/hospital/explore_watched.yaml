# yaml-language-server: $schema=../tree.schema.json
description: >-
  The door stack's exploration (explore.yaml) watched: beside it, WatchDoorStack fails as
  soon as its picture is clearly wrong (a room measured twice, through a loop's second
  door; or a minute without a room measured or a door taken off the stack: stuck at a
  door) or PICO has stood 15 s (moved less than the mission guard's 0.1 m, whatever the
  moves report: a drive and the safety layer taking turns at a door), which ends the
  exploration there (the default tree then hands over to the grid, from where PICO stands,
  backing off first when it stood); while the picture holds and PICO moves it only watches.
root:
  type: Parallel
  name: Explore by the door stack, watched
  policy: success_on_one
  children:
    - include: explore.yaml
    - {type: WatchDoorStack, name: "Door stack's picture still sound?"}
