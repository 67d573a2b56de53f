# The source study's large arena: 52 x 15 m on the NIST 1.2 m grid. A corridor (y 6-9 m) runs
# the length of the arena with rooms on both sides; doorways are one grid unit wide.
# Ramps: a ramp-platform-ramp bridge in the corridor, an elevated flat ramp (platform) with two
# inclined ramps in room S2, a half-ramp ridge in N1, a full-ramp ridge in N3 and a platform
# with one ramp in S4. Eleven victims, three partly hidden behind wall stubs or platforms.
format: rescue-arena/1
name: large_52x15
size: [52.0, 15.0]
perimeter: true
wall_defaults: {height: 1.2, thickness: 0.1}
elements:
  # corridor, south side (doorways at x 4.8-6.0, 16.8-18.0, 28.8-30.0, 40.8-42.0)
  - wall: {from: [0.0, 6.0], to: [4.8, 6.0]}
  - wall: {from: [6.0, 6.0], to: [16.8, 6.0]}
  - wall: {from: [18.0, 6.0], to: [28.8, 6.0]}
  - wall: {from: [30.0, 6.0], to: [40.8, 6.0]}
  - wall: {from: [42.0, 6.0], to: [52.0, 6.0]}
  # corridor, north side (doorways at x 10.8-12.0, 25.2-26.4, 34.8-36.0, 46.8-48.0)
  - wall: {from: [0.0, 9.0], to: [10.8, 9.0]}
  - wall: {from: [12.0, 9.0], to: [25.2, 9.0]}
  - wall: {from: [26.4, 9.0], to: [34.8, 9.0]}
  - wall: {from: [36.0, 9.0], to: [46.8, 9.0]}
  - wall: {from: [48.0, 9.0], to: [52.0, 9.0]}
  # room dividers: south rooms S1-S4, north rooms N1-N4
  - wall: {from: [12.0, 0.0], to: [12.0, 6.0]}
  - wall: {from: [24.0, 0.0], to: [24.0, 6.0]}
  - wall: {from: [36.0, 0.0], to: [36.0, 6.0]}
  - wall: {from: [18.0, 9.0], to: [18.0, 15.0]}
  - wall: {from: [30.0, 9.0], to: [30.0, 15.0]}
  - wall: {from: [42.0, 9.0], to: [42.0, 15.0]}
  # wall stubs that hide victims
  - wall: {from: [7.2, 0.0], to: [7.2, 2.4]}
  - wall: {from: [27.0, 12.0], to: [29.95, 12.0]}
  # corridor bridge: up, platform, down
  - inclined_ramp: {at: [19.8, 7.5], size: [1.2, 1.2], rise: 0.339, heading: 0}
  - flat_ramp: {at: [21.6, 7.5], size: [2.4, 1.2], height: 0.339}
  - inclined_ramp: {at: [23.4, 7.5], size: [1.2, 1.2], rise: 0.339, heading: 180}
  # room S2: a large elevated flat ramp with a ramp at each end
  - inclined_ramp: {at: [15.6, 2.4], size: [1.2, 1.2], rise: 0.339, heading: 0}
  - flat_ramp: {at: [18.0, 2.4], size: [3.6, 2.4], height: 0.339}
  - inclined_ramp: {at: [20.4, 2.4], size: [1.2, 1.2], rise: 0.339, heading: 180}
  # room N1: a ridge of half ramps (0.178 m over 1.2 m)
  - inclined_ramp: {at: [6.6, 12.0], size: [1.2, 1.2], rise: 0.178, heading: 180}
  - inclined_ramp: {at: [5.4, 12.0], size: [1.2, 1.2], rise: 0.178, heading: 0}
  # room N3: a ridge of full ramps
  - inclined_ramp: {at: [34.2, 12.0], size: [1.2, 1.2], rise: 0.339, heading: 180}
  - inclined_ramp: {at: [33.0, 12.0], size: [1.2, 1.2], rise: 0.339, heading: 0}
  # room S4: a platform reached by one ramp
  - inclined_ramp: {at: [45.0, 3.0], size: [1.2, 1.2], rise: 0.339, heading: 0}
  - flat_ramp: {at: [46.8, 3.0], size: [2.4, 2.4], height: 0.339}
victims:
  - {at: [2.0, 2.0], heading: 0, pose: lying}          # S1
  - {at: [8.0, 1.0], heading: 0, pose: sitting}        # S1, behind the stub at x = 7.2
  - {at: [18.0, 3.2], heading: 0, pose: lying}         # S2, on the platform
  - {at: [30.6, 1.2], heading: 90, pose: lying}        # S3
  - {at: [33.0, 4.8], heading: -90, pose: sitting}     # S3
  - {at: [50.5, 1.2], heading: 90, pose: lying}        # S4, behind the platform
  - {at: [47.4, 3.8], heading: 180, pose: sitting}     # S4, on the platform
  - {at: [2.0, 13.5], heading: -90, pose: sitting}     # N1
  - {at: [28.5, 13.5], heading: 180, pose: lying}      # N2, behind the stub at y = 12
  - {at: [39.0, 13.6], heading: 0, pose: lying}        # N3
  - {at: [50.0, 13.5], heading: -135, pose: sitting}   # N4
robot: {at: [1.2, 7.5], heading: 0}
route: [[5.4, 7.5], [5.4, 4.8], [5.4, 3.2], [3.2, 3.2], [10.4, 3.2], [9.2, 1.6], [5.4, 4.8], [5.4, 7.5],
        [11.4, 7.5], [11.4, 10.2], [11.4, 12.0], [3.0, 12.0], [11.4, 12.0], [11.4, 10.2],
        [11.4, 7.5],
        [17.4, 7.5], [17.4, 4.8], [14.0, 4.5], [14.0, 2.4], [16.8, 2.4], [19.4, 2.4],
        [21.8, 2.4], [21.8, 4.6], [17.4, 4.8], [17.4, 7.5],
        [18.4, 7.5], [24.8, 7.5], [25.8, 7.5], [25.8, 10.2], [25.8, 13.4], [26.6, 13.4],
        [25.8, 10.2],
        [25.8, 7.5],
        [29.4, 7.5], [29.4, 4.8], [29.4, 3.0], [34.5, 3.0], [29.4, 4.8], [29.4, 7.5],
        [35.4, 7.5], [35.4, 10.2], [35.4, 12.0], [31.2, 12.0], [35.4, 12.0], [38.0, 12.0],
        [35.4, 10.2], [35.4, 7.5],
        [41.4, 7.5], [41.4, 4.8], [42.6, 3.0], [44.0, 3.0], [46.4, 3.0], [43.6, 3.0],
        [42.6, 1.0], [48.8, 1.0], [42.6, 1.0], [41.4, 4.8], [41.4, 7.5],
        [47.4, 7.5], [47.4, 10.2], [47.4, 11.4], [48.8, 12.4], [45.0, 13.0], [47.4, 10.2], [47.4, 7.5],
        [50.4, 7.5]]
goal: [50.4, 7.5]
