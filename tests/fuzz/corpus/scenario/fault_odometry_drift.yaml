# Fault: wheel slip noise and gyro drift well beyond a calibrated robot's: 5 % per-step
# wheel distance noise and a gyro bias of 0.0003 rad/s (0.017 deg/s) with white noise. The
# map is built from the drifting odometry; the mission must still finish.
format: rescue-scenario/1
name: fault_odometry_drift
arena: small_6x4.yaml
seed: 1
sensing:
  odometry: {linear_noise: 0.05, gyro_noise: 0.02, gyro_bias: 0.0003}
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - odometry.position_error_m >= 0.2
  - victims.found == 4
  - victims.max_error_m <= 0.35
  - metric_map.occupied_precision >= 0.75
  - metric_map.occupied_recall >= 0.85
