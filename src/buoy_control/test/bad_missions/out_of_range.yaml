# expect: out_of_range.yaml:13: segments[0].glide.wing_angle: 85 deg is outside 5..75 deg
# expect: out_of_range.yaml:7: limits.hull_pressure: [110000, 80000] Pa must have low < high
# expect: out_of_range.yaml:6: limits.mission_timeout: -5 s is outside
name: ranges
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: -5,
         hull_pressure: [110000, 80000]}
segments:
  - glide:
      yos: 2
      top: 2.0
      bottom: 8.0
      wing_angle: 85
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
