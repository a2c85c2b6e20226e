# yaml-language-server: $schema=../tree.schema.json
description: Drive to a point 0.2 m before the exit's centre, facing out, re-detecting the exit on the way.
root: {type: DriveToExit, name: Drive to the exit mouth, offset_m: 0.2}
