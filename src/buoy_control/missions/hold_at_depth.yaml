# Hold 2 m for half an hour: a quiet mission to strike faults into (the scenarios of
# buoy_bringup), or to watch the depth controller's dead band and nudges.
name: hold-at-depth
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 3000
  # A tank-scale buoy moves 0.2 m/s at most: 3 s without a reading is 0.6 m. The margin over
  # the 1 s default is for the simulated graph sped up on a loaded desk, where readings have
  # been measured to arrive up to 1.3 s late (replay's lateness figure).
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
segments:
  - hold: {depth: 2.0, duration: 1800, dead_band: 0.3}
