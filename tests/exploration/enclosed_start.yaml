# An arena whose start is walled in (1.3 m a side round the robot) and has no route: the
# exploration must end with start_enclosed, not wander or hang.
format: rescue-arena/1
name: enclosed_start
size: [3.6, 3.6]
perimeter: true
wall_defaults: {height: 1.2, thickness: 0.1}
elements:
  - wall: {from: [0.0, 1.3], to: [1.35, 1.3]}
  - wall: {from: [1.3, 0.0], to: [1.3, 1.35]}
victims:
  - {at: [2.8, 2.8], heading: 0, pose: sitting}
robot: {at: [0.6, 0.6], heading: 90}
goal: [2.4, 2.4]
