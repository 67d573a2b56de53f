# The study's large arena explored without its route (issue 9). Far from the target (95 % of
# the reachable floor within 1800 s, every victim): measured in session 26 (fitted ramp slopes
# by default, the corridor bridge crossed) 0.63 of the 626 m^2 reachable floor at the budget,
# 4 of 11 victims (3 false; seed 2: 0.62, 7 of 11, 0 false); 0.41 and 4 of 11 before, the
# bridge never climbed (README "Exploration"; about 6 min). The expectations hold what it does
# now, so that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_large_52x15
arena: ../arenas/large_52x15.yaml
seed: 1
exploration: {budget_s: 1800}
expect:
  - exploration.coverage >= 0.55
  - victims.found >= 3
  - victims.false_victims <= 3
