# The small arena explored without its route (issue 9): frontiers on the maps as they grow,
# then the navigation to the goal over them. `rescue scenario assets/scenarios/explore_small_6x4.yaml`
# (about 30 s); the test suite runs it. Targets: 95 % of the true reachable floor and every
# victim within 300 s (README "Exploration" says what is met).
format: rescue-scenario/1
name: explore_small_6x4
description: Exploration instead of the route, then semantic and topological maps, victims, navigation.
arena: ../arenas/small_6x4.yaml
seed: 1
exploration: {budget_s: 300}
expect:
  # Session 27 (goals by what their looks see): `explored` at 287 s with 0.99 and 4 of 4, 2
  # false; seeds 1-12 (scripts/eval-explore) `explored` at 177-299 s, 0.978-1.000, 4 of 4 each,
  # 1 or 2 false. Session 28 (targets scored by the time they take): `explored` at 252 s with
  # 1.00, 4 of 4, none false; seeds 1-12 both targets in 11 (seed 4 `stuck` at 131 s with 0.93
  # after five tilts at the east ramp), 12 false in all. Session 29 (the unknown each look
  # would see in its gain): `explored` at 173 s with 0.99, 4 of 4, 1 false; seeds 1-12 both
  # targets in 12 (seed 7 `stuck` at 155 s with 0.97 and 4 of 4), 10 false in all.
  - exploration.stop_reason == "explored"
  # It ended for want of frontiers, so it checked for them first, with the final rules
  # (deeper class fill, smaller clusters) from then on (session 38).
  - exploration.final_rules_from_s >= 0
  - exploration.time_s <= 300
  - exploration.coverage >= 0.95
  - victims.found >= 4
  - victims.false_victims <= 2
  # 0.64 measured (0.64-0.76 over seeds 1-6, scripts/eval-explore): the map carries the
  # odometry's drift, 0.3 m and 1.2 deg here, up to 6.7 deg in other seeds from turns on the
  # ramps (README "Exploration").
  - metric_map.occupied_precision >= 0.6
  - topology.edges_crossing_walls == 0
