# Bad input for exploration: the start is walled in. The run ends at once with the reason.
format: rescue-scenario/1
name: explore_enclosed_start
arena: enclosed_start.yaml
seed: 1
expect:
  - exploration.stop_reason == "start_enclosed"
  - exploration.time_s <= 60
