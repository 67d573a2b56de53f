# The study's large arena explored without its route (issue 9). Short of the target (95 % of
# the reachable floor within 1800 s, every victim): measured in session 29 (the unknown each
# look would see in its gain) 0.87 of the 626 m^2 reachable floor at the budget, 9 of 11
# victims, 1 false; session 28 (targets scored by the time they take: turns in place and
# ramps) 0.81, 9 of 11, none false; session 27 (goals by what their looks see) 0.76 and 8;
# session 26 (fitted ramp slopes by default, the corridor bridge crossed) 0.63 and 4 of 11 (3
# false); 0.41 and 4 of 11 before, the bridge never climbed (README "Exploration"; about
# 7 min). The expectations hold what it does now, so that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_large_52x15
arena: ../arenas/large_52x15.yaml
seed: 1
exploration: {budget_s: 1800}
expect:
  - exploration.coverage >= 0.8
  - victims.found >= 8
  - victims.false_victims <= 2
