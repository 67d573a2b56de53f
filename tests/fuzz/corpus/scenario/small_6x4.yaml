# The source study on its small arena, every module on, the shipped robot and sensing.
# `rescue scenario assets/scenarios/small_6x4.yaml` (about 15 s); the test suite runs it.
format: rescue-scenario/1
name: small_6x4
description: Mapping drive, semantic and topological maps, victims, navigation to the goal.
arena: small_6x4.yaml
seed: 1
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - navigation.path_ratio <= 1.5
  - victims.found == 4
  - victims.false_victims <= 1
  - victims.max_error_m <= 0.3
  - metric_map.occupied_precision >= 0.8
  - metric_map.occupied_recall >= 0.85
  - semantic.mean_iou >= 0.7
  - topology.edges_crossing_walls == 0
