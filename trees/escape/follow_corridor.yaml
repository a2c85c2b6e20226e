# yaml-language-server: $schema=../tree.schema.json
description: >-
  Follow the exit corridor in its centre, aligned with its walls, until more than 1 m is free
  on both sides; when it turns out a dead end or the robot stops moving, count it against the
  exit, back off the way the robot came and start over.
root:
  type: Selector
  name: Follow the corridor or give the exit up
  memory: true
  children:
    - {type: FollowCorridor, name: Follow the corridor out, free_m: 1.0}
    - type: SuccessIsFailure
      name: Then start over
      child:
        type: Sequence
        name: Give the way up and back off
        memory: true
        children:
          - {type: GiveUpExit, name: Count the failure against the exit}
          - {type: BackOff, name: Back off the way we came, distance_m: 0.3, passage: true}
