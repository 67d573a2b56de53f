# The small arena explored as explore_small_6x4 does, with the options as they were by default
# until session 24: the floor a box in the physics (a turn in place away from the arena's centre
# slides the chassis), no localization while mapping, and neither the level-ramp nor the
# look-at-start rule (`rescue mission --explore --box-floor --no-wall-match --no-height-anchor
# --no-level-ramps-are-floor --no-look-at-start`). Over seeds 1-12 (scripts/eval-explore) both
# targets in 8 of 12 with these, 10 of 12 with session 24's defaults (README "Exploration"). Its
# hashes were the ones explore_small_6x4 had before session 24, until session 25's odometry
# heading (roll and pitch in the gyro's heading rate; no option brings the old one back). Since
# session 26 it has that session's ramp rules too (fitted slopes, goals off the slopes), and
# since session 29 the unknown in view in each target's gain. Session 36's defaults (hit
# heights, the explorer's turns at 1.2 rad/s) are left out: the surfaces at voxel centres and
# the controller's turns, as here before them (with both, `explored` at 135 s, 1.00 and 4 of 4,
# but the map's precision 0.581 against its 0.6, session 35; its drift without localization).
format: rescue-scenario/1
name: explore_small_6x4_box
description: The small arena's exploration on the floor box without localization or the two rules.
arena: ../arenas/small_6x4.yaml
seed: 1
plane_floor: false
exploration: {budget_s: 300, level_ramps_are_floor: false, look_at_start: false,
              hit_heights: false, turn_rate: 0}
localization: {wall_match: false, height_anchor: false}
expect:
  # Session 25 (the odometry's heading): `stuck` at 144 s, every victim found and the whole
  # reachable floor seen, then eight targets given up in a row (frontiers its looks do not
  # clear); `explored` at 174 s before; session 26 `explored` at 231 s with 0.98; session 27
  # (goals by view) `stuck` at 120 s with 0.97, 4 of 4 and none false; session 28 (targets
  # scored by time) `explored` at 209 s with 1.00, 4 of 4 and 1 false; session 29 (the
  # unknown in view) `explored` at 218 s with 1.00, 4 of 4 and none false. Either ends
  # it with the work done (the coverage and victims below); the budget or a tip-over does not.
  - exploration.stop_reason != "time_budget"
  - exploration.stop_reason != "tipped_over"
  - exploration.time_s <= 300
  - exploration.coverage >= 0.9
  - victims.found >= 3
  # 2 measured in session 26 (1 before; 0 to 2 over the small arena's explorations).
  - victims.false_victims <= 2
  # 0.64 measured (0.64-0.76 over seeds 1-6, scripts/eval-explore): the map carries the
  # odometry's drift, 0.3 m and 1.2 deg here, up to 6.7 deg in other seeds from turns on the
  # ramps (README "Exploration").
  - metric_map.occupied_precision >= 0.6
  - topology.edges_crossing_walls == 0
