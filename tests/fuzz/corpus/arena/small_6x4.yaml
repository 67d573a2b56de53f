# The source study's small arena: 6 x 4 m on the NIST 1.2 m grid.
# An elevated flat ramp (platform) reached by two 15.8 deg inclined ramps, two wall stubs and
# four victims, two of them partly hidden behind walls.
format: rescue-arena/1
name: small_6x4
size: [6.0, 4.0]
perimeter: true
wall_defaults: {height: 1.2, thickness: 0.1}
elements:
  - wall: {from: [2.4, 0.0], to: [2.4, 1.2]}
  - wall: {from: [4.8, 0.0], to: [4.8, 0.6]}
  - inclined_ramp: {at: [1.8, 3.0], size: [1.2, 1.2], rise: 0.339, heading: 0}
  - flat_ramp: {at: [3.6, 3.0], size: [2.4, 1.2], height: 0.339, heading: 0}
  - inclined_ramp: {at: [4.2, 1.8], size: [1.2, 1.2], rise: 0.339, heading: 90}
victims:
  - {at: [5.45, 0.45], heading: 90, pose: lying}
  - {at: [3.0, 0.45], heading: 180, pose: sitting}
  - {at: [5.45, 3.3], heading: 0, pose: lying}
  - {at: [0.35, 3.6], heading: -45, pose: sitting}
robot: {at: [0.6, 0.6], heading: 90}
route: [[0.6, 1.8], [1.5, 1.2], [3.0, 1.8], [3.0, 1.2], [3.0, 1.8], [0.6, 1.8], [0.6, 3.0], [1.2, 3.0],
        [3.0, 3.0], [4.2, 2.9], [4.2, 1.9], [4.2, 0.9], [5.2, 1.6]]
goal: [5.4, 1.8]
