# The demo mission in the paper's 10 m tank: an Argo profile, a switch to Glider mode,
# three yos, a switch back to Argo mode and an Argo ascent to the surface.
name: tank-demo
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1800
  # A tank-scale buoy moves 0.2 m/s at most: 3 s without a reading is 0.6 m. The margin over
  # the 1 s default is for the simulated graph sped up on a loaded desk, where readings have
  # been measured to arrive up to 1.3 s late (replay's lateness figure).
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
  hull_pressure: [80000, 110000]
  stuck: {window: 60, min_motion: 0.05}
segments:
  - argo_profile:
      park_depth: 4.0
      park_time: 60
      park_dead_band: 0.3
      profile_depth: 7.0
      descent_buoyancy: 0.1
      ascent_rate: 0.1
      surface_time: 10
      cycles: 1
      timeouts: {descent: 120, park: 180, ascent: 180}
  - glide:
      yos: 3
      top: 2.0
      bottom: 7.0
      wing_angle: 30
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
      yo_timeout: 240
  - ascent: {}
