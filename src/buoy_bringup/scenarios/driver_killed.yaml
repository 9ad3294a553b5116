description: >
  the ballast driver's process is killed mid-hold; the launcher respawns it and the
  supervisor's emergency command reaches the pump through the new process
# hold_at_depth.yaml with the ballast stale after 2 s: the launcher waits 1 s of wall time
# before it respawns a driver, and a new process takes more than another second to start,
# so the gap is over 2 s of simulation time at any speed factor of 1 or more.
mission:
  name: hold-at-depth
  water_depth: 10.0
  limits:
    max_depth: 9.0
    mission_timeout: 3000
    stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 2.0}
    heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
  segments:
    - hold: {depth: 2.0, duration: 1800, dead_band: 0.3}
strike: {phase: hold, depth: 1.5}
fault: {kill: ballast_driver}
expect: {cause: stale, latch_within: 10, surface_within: 150}
