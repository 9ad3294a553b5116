# expect: band_upside_down.yaml:10: segments[0].glide.top: band upside down: top 7 m must be shallower than bottom 3 m
name: upside-down
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1200
segments:
  - glide:
      yos: 1
      top: 7.0
      bottom: 3.0
      wing_angle: 30
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
