# One Argo cycle scaled to the 10 m tank: descend to park at 3 m, drift 90 s holding
# park depth, descend to 8 m, ascend at 0.1 m/s, 20 s at the surface.
name: argo-cycle
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1200
  # As hold_at_depth.yaml: margins for the simulated graph sped up on a loaded desk.
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
segments:
  - argo_profile:
      park_depth: 3.0
      park_time: 90
      park_dead_band: 0.3
      profile_depth: 8.0
      descent_buoyancy: 0.1
      ascent_rate: 0.1
      surface_time: 20
      cycles: 1
      timeouts: {descent: 120, park: 200, profile_descent: 120, ascent: 200, surface: 60}
