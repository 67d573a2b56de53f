# A generated arena (arena-gen seed 3004, 8.4 x 6 m: 7 x 5 cells) of the held-out test split:
# never used to train or validate the networks or to tune the mapping and topology. Its
# generated route shows the camera 3 of its 4 victims (victims_in_view).
format: rescue-scenario/1
name: generated_3004
generated_arena: {seed: 3004, size: [8.4, 6.0]}
seed: 1
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - victims.found >= 3
  - victims.false_victims <= 1
  - victims.max_error_m <= 0.3
  - metric_map.occupied_precision >= 0.8
  - semantic.mean_iou >= 0.75
  - topology.edges_crossing_walls == 0
