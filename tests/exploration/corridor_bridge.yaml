# The large arena's corridor bridge on its own: a 3 m corridor, ramp-platform-ramp across it.
format: rescue-arena/1
name: corridor_bridge
size: [14.0, 3.0]
perimeter: true
wall_defaults: {height: 1.2, thickness: 0.1}
elements:
  - inclined_ramp: {at: [4.8, 1.5], size: [1.2, 1.2], rise: 0.339, heading: 0}
  - flat_ramp: {at: [6.6, 1.5], size: [2.4, 1.2], height: 0.339}
  - inclined_ramp: {at: [8.4, 1.5], size: [1.2, 1.2], rise: 0.339, heading: 180}
victims:
  - {at: [12.5, 1.5], heading: 0, pose: lying}
robot: {at: [1.2, 1.5], heading: 0}
goal: [13.0, 1.5]
