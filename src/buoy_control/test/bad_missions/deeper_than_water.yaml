# expect: deeper_than_water.yaml:6: limits.max_depth: 12 m is deeper than the water (water_depth 10 m)
# expect: deeper_than_water.yaml:12: segments[1].hold.depth: 11 m is deeper than the water (water_depth 10 m)
name: deep
water_depth: 10.0
limits:
  max_depth: 12.0
  mission_timeout: 1200
segments:
  - ascent: {}
  - hold:
      duration: 60
      depth: 11.0
