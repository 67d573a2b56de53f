# Pioneer P3-AT with an ASUS Xtion (format rescue-robot/1). Metres, kilograms, degrees.
# Sources: the p3at_tutorial Gazebo model and the Xtion data sheet (see README, "Robot").
format: rescue-robot/1
name: p3at
physics: {tick_hz: 240, solver_iterations: 30}   # 60 Hz fails the ramp; 10 iterations creep
chassis: {size: [0.42, 0.28, 0.19], mass: 12.0, clearance: 0.08}   # collision box
wheels:
  radius: 0.11
  width: 0.08
  mass: 0.5
  track: 0.40        # left-right wheel centre distance
  wheelbase: 0.27    # front-rear axle distance
  friction: 1.0
  max_torque: 0.001  # per wheel, N m: too weak to turn the wheels on the floor
  max_acceleration: 0.5   # m/s^2 at the rim (the firmware's ramp; ARIA's default is 0.3)
odometry:
  yaw_source: gyro        # gyro-corrected odometry; 'wheels' uses effective_track instead
  effective_track: 0.60   # in-place turns give ~0.66 of the kinematic yaw rate (skid)
  linear_noise: 0.0       # share of each step's distance (sigma)
  angular_noise: 0.0      # wheels only: share of each step's yaw (sigma)
  gyro_noise: 0.0         # rad/s per reading (sigma)
  gyro_bias: 0.0          # rad/s
controller:
  rate_hz: 30
  speed: 0.2                  # m/s, as in the source study
  heading_gain: 1.5           # rad/s per rad of heading error
  max_turn_rate: 0.8          # rad/s
  min_turn_rate: 0.15         # rad/s
  turn_in_place_above_deg: 25
  waypoint_tolerance: 0.12    # m
camera:
  rate_hz: 30
  width: 640
  height: 480
  hfov_deg: 58
  vfov_deg: 45
  min_range: 0.8
  max_range: 3.5
  mount: {xyz: [0.15, 0.0, 0.2], rpy_deg: [0, 8, 0]}   # from the chassis centre; pitch down
  depth_noise: {enabled: true, a: 0.0012, b: 0.0019, c: 0.4}   # sigma(z) = a + b (z - c)^2
