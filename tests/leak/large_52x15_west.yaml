# The leak check's shortened large-arena mission (README "Sanitizers, leaks and memory"): the
# large arena's grid, truth and networks at full size, every module on, the first eight
# waypoints of its route (the west rooms and back) and a goal in the south-west room, so that
# the drive, the segmentation, the victim search, the topology, the navigation, the exports and
# the pictures all run in a few simulated minutes. Run under the sanitizer build:
#   build-asan/app/rescue scenario tests/leak/large_52x15_west.yaml --out /tmp/leak
format: rescue-scenario/1
name: large_52x15_west
arena: ../../assets/arenas/large_52x15.yaml
seed: 1
route: [[5.4, 7.5], [5.4, 4.8], [5.4, 3.2], [3.2, 3.2], [10.4, 3.2], [9.2, 1.6], [5.4, 4.8], [5.4, 7.5]]
goal: [3.2, 3.2]
expect:
  - route_completed == true
  - navigation.goal_reached == true
