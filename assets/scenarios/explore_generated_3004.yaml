# A generated arena (arena-gen seed 3004, 8.4 x 6 m, held-out split) explored without its
# generated route (issue 9). Far from the target (95 % of the reachable floor, every victim):
# the robot's map joins only about 4 m^2 of free floor to its start (the measured 0.37 of the
# 26 m^2 reachable floor, no victim; README "Exploration"). The expectations hold what it does
# now, so that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_generated_3004
generated_arena: {seed: 3004, size: [8.4, 6.0]}
seed: 1
exploration: {}
expect:
  - exploration.coverage >= 0.3
  - victims.false_victims <= 1
  - metric_map.occupied_precision >= 0.6
