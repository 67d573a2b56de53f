# Fault: the front-left wheel jams 40 s into the mapping drive and stays jammed (its motor
# holds it at rest with its full torque). A second after the wheel stops turning while its
# motor drives it, the stall check stops the robot (stop_reason wheel_stalled, as the P3-AT
# firmware's stall stop would) instead of dragging it on with odometry that under-counts
# the left side (which, tried without the check, tipped the robot over a ramp's edge 70 s
# later). The maps built so far are written and scored.
format: rescue-scenario/1
name: fault_stuck_wheel
arena: ../arenas/small_6x4.yaml
seed: 1
faults:
  stuck_wheel: {wheel: front_left, from_s: 40}
expect:
  - stop_reason == wheel_stalled
  - odometry.stalled_wheel == front_left
  # 1.0 s on the floor box, 1.19 s on the plane (session 24's default): a stall counts only
  # while the wheel is driven at over 1 rad/s, and the jam can come while it turns slower.
  - faults.stuck_wheel.stuck_s < 1.3
  - metric_map.occupied_precision >= 0.8
  - victims.false_victims <= 1
