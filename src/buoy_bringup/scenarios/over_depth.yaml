description: >
  the buoy takes on 0.8 kg of water for 30 s, more than the pump can lift, and sinks
  through max_depth; once the water is gone the emergency ascent brings it up
mission:
  name: hold-shallow
  water_depth: 10.0
  limits:
    max_depth: 4.0
    mission_timeout: 3000
    stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
    heartbeat_timeout: 6.0   # as hold_at_depth.yaml: margin for a loaded sped-up desk
  segments:
    - hold: {depth: 2.0, duration: 1800, dead_band: 0.3}
strike: {phase: hold, depth: 1.5}
fault: {device: plant, fault: flood, duration: 30.0, value: 0.8}
expect: {cause: over_depth, latch_within: 30, surface_within: 300}
