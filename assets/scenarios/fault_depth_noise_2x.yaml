# Fault: depth noise at twice the Xtion's (sigma(z) doubled at every range), nothing else
# changed. The metric map's precision and the segmentation degrade; the mission must not fail.
format: rescue-scenario/1
name: fault_depth_noise_2x
arena: ../arenas/small_6x4.yaml
seed: 1
sensing:
  depth_noise_scale: 2.0
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - victims.found == 4
  - metric_map.occupied_precision >= 0.78
  - metric_map.occupied_recall >= 0.9
  - semantic.mean_iou >= 0.7
