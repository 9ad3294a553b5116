# A pure glide leg: wings to 30 deg at the surface, three yos between 2 m and 8 m, then
# wings back to Argo mode and up to the surface.
name: glide-leg
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1500
  # As hold_at_depth.yaml: margins for the simulated graph sped up on a loaded desk.
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
segments:
  - glide:
      yos: 3
      top: 2.0
      bottom: 8.0
      wing_angle: 30
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
      yo_timeout: 300
  - ascent: {surface_time: 5}
