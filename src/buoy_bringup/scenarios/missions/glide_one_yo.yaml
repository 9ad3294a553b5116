# One yo of glide_leg.yaml (2 m to 8 m, wings at 30 deg) and the ascent: a short mission
# that completes, for the scenarios that kill the safety supervisor in a glide dive.
name: glide-one-yo
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 900
  # As glide_leg.yaml: margins for the simulated graph sped up on a loaded desk.
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0   # 12 of the mission node's 2 Hz states (default 3 s)
segments:
  - glide:
      yos: 1
      top: 2.0
      bottom: 8.0
      wing_angle: 30
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
      yo_timeout: 300
  - ascent: {surface_time: 5}
