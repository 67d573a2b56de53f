# Bad input for exploration: motors too weak to move the robot. The run ends with the reason
# (the motor firmware's stall stop, after a second), not at the end of the time budget.
format: rescue-scenario/1
name: explore_weak_motors
arena: ../../assets/arenas/small_6x4.yaml
robot: p3at_weak_motors.yaml
seed: 1
exploration: {}
expect:
  - exploration.stop_reason == "wheel_stalled"
  - exploration.time_s <= 20
