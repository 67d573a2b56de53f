# The source study on its large arena (52 x 15 m, 66-waypoint route, 11 victims), every module
# on: about 6 minutes here. Issue 7's target: the goal reached and every victim found.
format: rescue-scenario/1
name: large_52x15
arena: large_52x15.yaml
seed: 1
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - navigation.path_ratio <= 1.5
  - victims.found == 11
  - victims.false_victims <= 1
  - victims.max_error_m <= 0.3
  - metric_map.occupied_recall >= 0.9
  - semantic.mean_iou >= 0.75
  - topology.edges_crossing_walls == 0
