# yaml-language-server: $schema=../tree.schema.json
description: >-
  Explore the building on the occupancy grid until no reachable frontier is left: plan to
  the nearest frontier, drive there until it has been seen; re-plan when clutter blocks the
  path, back off when wedged, re-localise when lost; a frontier visited three times without
  being seen is given up.
root:
  type: Retry
  name: Until no reachable frontier is left (at most 3000 visits)
  num_failures: 3000
  child:
    type: Selector
    name: Explored, or look at the nearest frontier
    memory: true
    children:
      - {type: IsExplored, name: "Every reachable frontier seen?"}
      - type: SuccessIsFailure
        name: Then look again
        child:
          type: Selector
          name: Go, or recover
          memory: true
          children:
            - type: Sequence
              name: To the nearest frontier
              memory: true
              children:
                - {type: PlanToFrontier, name: Plan to the nearest frontier}
                - {type: FollowPath, name: Drive until the frontier is seen, until_seen: true, stop: false}
            - type: Sequence
              name: Back off when wedged
              memory: true
              children:
                - {type: HasFailedBecause, name: "Blocked?", reasons: [setpoint_blocked]}
                - {type: BackOffOnGrid, name: Back off from the nearest thing}
            - type: Sequence
              name: Re-localise
              memory: true
              children:
                - {type: HasFailedBecause, name: "Pose lost?", reasons: [pose_lost]}
                - {type: Relocalise, name: Re-localise}
            - {type: HasFailedBecause, name: "Clutter on the path or frontier out of reach?", reasons: [path_blocked, frontier_unreachable, no_route]}
