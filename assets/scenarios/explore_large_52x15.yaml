# The study's large arena explored without its route (issue 9). Far from the target (95 % of
# the reachable floor within 1800 s, every victim): measured 0.38 of the 626 m^2 reachable
# floor, 3 of 11 victims (2 false), ended `explored` at 815 s in the ramp field, a pocket its
# own map does not join to the rest (README "Exploration"; about 4 min). The expectations hold
# what it does now, so that a change that makes it worse shows.
format: rescue-scenario/1
name: explore_large_52x15
arena: ../arenas/large_52x15.yaml
seed: 1
exploration: {budget_s: 1800}
expect:
  - exploration.coverage >= 0.35
  - victims.found >= 2
  - victims.false_victims <= 2
