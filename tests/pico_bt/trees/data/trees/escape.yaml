description: Escape the room, looking for the exit twice (test fixture for the tree loader).
mission: escape_room
time_limit_s: 300
tick_hz: 10
safety: {distance_m: 0.15}
root:
  type: Sequence
  name: Escape
  children:
    - type: Selector
      name: FindOrSearch
      memory: true
      children:
        - type: IsExitVisible
        - include: subtrees/find_exit.yaml
          name: FindExit
    - type: Retry
      num_failures: 3
      child:
        type: DriveForward
        speed_mps: 0.3
    - include: subtrees/find_exit.yaml
