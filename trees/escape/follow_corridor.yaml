# yaml-language-server: $schema=../tree.schema.json
description: Follow the exit corridor in its centre, aligned with its walls, until more than 1 m is free on both sides.
root: {type: FollowCorridor, name: Follow the corridor out, free_m: 1.0}
