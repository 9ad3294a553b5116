description: >
  a mission whose ballast_range is wider than the tank (-800 mL against the tank's
  -500 mL) aborts on a leak mid-hold: the emergency goes to the tank's own lightest limit,
  which the pump reaches, and the buoy surfaces
# hold_at_depth.yaml with the file's ballast_range wider than the sim's accepted -500 mL.
mission:
  name: hold-wide-ballast
  water_depth: 10.0
  vehicle: {ballast_range: [-800.0, 500.0]}
  limits:
    max_depth: 9.0
    mission_timeout: 3000
    stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
    heartbeat_timeout: 6.0   # as hold_at_depth.yaml: margin for a loaded sped-up desk
  segments:
    - hold: {depth: 2.0, duration: 1800, dead_band: 0.3}
strike: {phase: hold, depth: 1.5}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 150}
