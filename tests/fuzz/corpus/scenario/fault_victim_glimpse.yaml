# Fault: victim 1 (sitting at [3.0, 0.45]) is in view of 2 of the detector's frames (0.4 s),
# then out of sight for good. The tracker reports a victim seen in 3 frames, so this one is
# missed; the report lists it under victims.unconfirmed (a candidate for a second look) with
# the true victim it lies next to.
format: rescue-scenario/1
name: fault_victim_glimpse
arena: small_6x4.yaml
seed: 1
faults:
  victim_glimpse: {victim: 1, frames: 2}
expect:
  - route_completed == true
  - navigation.goal_reached == true
  - faults.victim_glimpse.frames_seen == 2
  - victims.found == 3
  - victims.missed.0 == 1
  - victims.unconfirmed.0.true_victim == 1
