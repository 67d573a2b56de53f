# The small arena explored as explore_small_6x4 does, with the options as they were by default
# until session 24: the floor a box in the physics (a turn in place away from the arena's centre
# slides the chassis), no localization while mapping, and neither the level-ramp nor the
# look-at-start rule (`rescue mission --explore --box-floor --no-wall-match --no-height-anchor
# --no-level-ramps-are-floor --no-look-at-start`). Over seeds 1-12 (scripts/eval-explore) both
# targets in 8 of 12 with these, 10 of 12 with today's defaults (README "Exploration"). Its
# hashes are the ones explore_small_6x4 had before session 24.
format: rescue-scenario/1
name: explore_small_6x4_box
description: The small arena's exploration on the floor box without localization or the two rules.
arena: ../arenas/small_6x4.yaml
seed: 1
plane_floor: false
exploration: {budget_s: 300, level_ramps_are_floor: false, look_at_start: false}
localization: {wall_match: false, height_anchor: false}
expect:
  - exploration.stop_reason == "explored"
  - exploration.time_s <= 300
  - exploration.coverage >= 0.9
  - victims.found >= 3
  - victims.false_victims <= 1
  # 0.64 measured (0.64-0.76 over seeds 1-6, scripts/eval-explore): the map carries the
  # odometry's drift, 0.3 m and 1.2 deg here, up to 6.7 deg in other seeds from turns on the
  # ramps (README "Exploration").
  - metric_map.occupied_precision >= 0.6
  - topology.edges_crossing_walls == 0
