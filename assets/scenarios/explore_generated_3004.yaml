# A generated arena (arena-gen seed 3004, 8.4 x 6 m, held-out split) explored without its
# generated route (issue 9). Short of the target (95 % of the reachable floor, every victim):
# measured 0.87 of the 26 m^2 reachable floor when the budget (401 s) ran out, all 4 victims
# and 4 false ones, the goal's corner not reached by the maps' graph (README "Exploration").
# The expectations hold what it does now, so that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_generated_3004
generated_arena: {seed: 3004, size: [8.4, 6.0]}
seed: 1
exploration: {}
expect:
  - exploration.coverage >= 0.8
  - victims.found >= 4
  - victims.false_victims <= 4
  - metric_map.occupied_precision >= 0.65
