description: Creep ahead until the exit comes into view (test fixture).
tick_hz: 5
root:
  type: Parallel
  name: Search
  policy: success_on_one
  children:
    - type: Inverter
      child: {type: IsExitVisible, name: NotYet}
    - type: DriveForward
      name: Creep
      speed_mps: 0.1
