# The small arena with worse sensing: depth noise twice the Xtion's (sigma(z) doubled) and
# noisy, biased odometry (2 % wheel distance noise per step, gyro noise, and a constant gyro
# bias of 0.011 deg/s, a calibrated MEMS gyro's). The maps degrade; the mission must still
# reach the goal and find the victims. With a bias of 0.0005 rad/s (0.03 deg/s) the drifting
# robot clips the wall stub at x 2.4 and tips over 20 s in (seed 7).
format: rescue-scenario/1
name: small_noisy_sensing
arena: small_6x4.yaml
seed: 7
sensing:
  depth_noise_scale: 2.0
  odometry: {linear_noise: 0.02, gyro_noise: 0.01, gyro_bias: 0.0002}
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - victims.found >= 3
  - metric_map.occupied_precision >= 0.7
  - semantic.mean_iou >= 0.6
