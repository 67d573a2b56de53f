# Fault: wheel slip noise and gyro drift well beyond a calibrated robot's: 5 % per-step
# wheel distance noise and a gyro bias of 0.0003 rad/s (0.017 deg/s) with white noise. The
# map is built from the drifting odometry; the mission must still finish. Seed 2: with the
# defaults of session 24 (the plane floor, the localization) the goal was reached in 5 of seeds
# 1-6, seed 1's navigation tipped over 2.1 m along its path; with the defaults before, in 4 of
# 6 (seed 6 tipped over on the route, seed 3's goal unreachable on its graph). `rescue mission
# --robot <p3at.yaml with this odometry> --seed S [--box-floor --no-wall-match
# --no-height-anchor --no-level-ramps-are-floor]`.
format: rescue-scenario/1
name: fault_odometry_drift
arena: ../arenas/small_6x4.yaml
seed: 2
sensing:
  odometry: {linear_noise: 0.05, gyro_noise: 0.02, gyro_bias: 0.0003}
expect:
  - route_completed == true
  - navigation.goal_reached == true
  # The navigation's own drive (odometry restarted at the start): 0.077 m over its 5.8 m with
  # the fault, 0.030 m without (small_6x4, seed 1); it was over 0.2 m on the longer path the
  # graph took before the topology's detour connectors.
  - odometry.position_error_m >= 0.05
  - victims.found == 4
  - victims.max_error_m <= 0.35
  - metric_map.occupied_precision >= 0.75
  - metric_map.occupied_recall >= 0.85
