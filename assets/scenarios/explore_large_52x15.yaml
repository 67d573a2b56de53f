# The study's large arena explored without its route (issue 9). Seed 1 meets the target (95 %
# of the reachable floor within 1800 s, every victim) since session 36, below; short of it
# before: measured in session 29 (the unknown each
# look would see in its gain) 0.87 of the 626 m^2 reachable floor at the budget, 9 of 11
# victims, 1 false; session 28 (targets scored by the time they take: turns in place and
# ramps) 0.81, 9 of 11, none false; session 27 (goals by what their looks see) 0.76 and 8;
# session 26 (fitted ramp slopes by default, the corridor bridge crossed) 0.63 and 4 of 11 (3
# false); 0.41 and 4 of 11 before, the bridge never climbed (README "Exploration"; about
# 7 min). Session 36 (hit heights, the explorer's turns at 1.2 rad/s, the level-only height
# anchor): 0.99 at the budget (90 % at 1659 s), 11 of 11 victims, 1 false: both targets (seeds
# 1-8: 0.403-0.990, both targets in seeds 1 and 8). The expectations hold what it does now, so
# that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_large_52x15
arena: ../arenas/large_52x15.yaml
seed: 1
exploration: {budget_s: 1800}
expect:
  - exploration.coverage >= 0.95
  - victims.found >= 10
  - victims.false_victims <= 2
