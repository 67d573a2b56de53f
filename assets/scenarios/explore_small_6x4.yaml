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
  - exploration.stop_reason == "explored"
  - exploration.time_s <= 300
  - exploration.coverage >= 0.9
  - victims.found >= 3
  # 2 measured with session 24's defaults (seeds 1-12: 0 to 2, scripts/eval-explore).
  - victims.false_victims <= 2
  # 0.64 measured (0.64-0.76 over seeds 1-6, scripts/eval-explore): the map carries the
  # odometry's drift, 0.3 m and 1.2 deg here, up to 6.7 deg in other seeds from turns on the
  # ramps (README "Exploration").
  - metric_map.occupied_precision >= 0.6
  - topology.edges_crossing_walls == 0
