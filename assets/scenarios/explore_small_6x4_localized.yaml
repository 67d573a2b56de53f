# The small arena explored as explore_small_6x4 does, with the odometry corrected while mapping:
# its x, y and heading against the walls seen before, its height against the ground seen
# before (`rescue mission --explore --wall-match --height-anchor`). Measured over seeds 1-12
# (scripts/eval-explore): both targets (95 % of the reachable floor and every victim within
# 300 s) in 11 of 12, against 8 without (README "Exploration"). Seed 1 here: `explored` at
# 219 s with 0.991, 4 of 4 victims (2 false), the odometry 0.06 m off, the goal reached.
# (Before session 20's attempt rule: 12 of 12, and here 207 s, 0.996, 1 false; the rule takes
# the large arena's exploration over its corridor bridge, README "Exploration".)
format: rescue-scenario/1
name: explore_small_6x4_localized
description: The small arena's exploration with the wall matcher and the height anchor.
arena: ../arenas/small_6x4.yaml
seed: 1
exploration: {budget_s: 300}
localization: {wall_match: true, height_anchor: true}
expect:
  - exploration.stop_reason == "explored"
  - exploration.time_s <= 300
  - exploration.coverage >= 0.95
  - victims.found >= 4
  - victims.false_victims <= 2
  - mapping_odometry.position_error_m <= 0.2
  - metric_map.occupied_precision >= 0.7
  - navigation.goal_reached == true
  - topology.edges_crossing_walls == 0
