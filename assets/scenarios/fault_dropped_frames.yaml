# Fault: 10 % of the camera's frames are lost before any module reads them (a flaky USB
# link), drawn from the seed's "faults" stream. Every module sees ~10 % fewer frames.
format: rescue-scenario/1
name: fault_dropped_frames
arena: ../arenas/small_6x4.yaml
seed: 1
faults:
  dropped_frames: 0.10
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - faults.dropped_frames.frames_dropped > 300
  - victims.found == 4
  - metric_map.occupied_precision >= 0.8
  - metric_map.occupied_recall >= 0.9
  - semantic.mean_iou >= 0.7
