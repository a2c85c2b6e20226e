# yaml-language-server: $schema=../tree.schema.json
description: >-
  The grid's frontier exploration (explore_frontiers.yaml) watched: beside it, WatchStanding
  fails once PICO has stood 15 s (moved less than the mission guard's 0.1 m, whatever the
  moves report: a drive and the safety layer taking turns, each pause restarting the drive's
  own stall window), and again every 5 s while it still stands; then give the frontier it
  was going to up, back off from the nearest thing and explore on, re-planning (at most
  five times; standing so a sixth time fails the phase, before the mission guard's 30 s).
root:
  type: Retry
  name: Explore on after standing (at most five times)
  num_failures: 5
  child:
    type: Selector
    name: Explore, or recover from standing
    memory: true
    children:
      - type: Parallel
        name: Explore the frontiers, watched
        policy: success_on_one
        children:
          - include: explore_frontiers.yaml
          - {type: WatchStanding, name: "PICO moving?"}
      - type: SuccessIsFailure
        name: Then explore on
        child:
          type: Sequence
          name: Recover from standing
          memory: true
          children:
            - {type: HasFailedBecause, name: "Stood too long?", reasons: [standing]}
            - {type: GiveUpFrontier, name: Give the frontier up}
            - type: FailureIsSuccess
              name: Explore on even when wedged
              child: {type: BackOffOnGrid, name: Back off from where PICO stood}
