# A mission of about a minute for the campaign tests: hold 1.5 m for 10 s, then surface.
name: short-hold
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 600
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
segments:
  - hold: {depth: 1.5, duration: 10, dead_band: 0.3}
  - ascent: {}
