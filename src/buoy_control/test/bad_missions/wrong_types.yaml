# expect: wrong_types.yaml:7: limits.max_depth: must be a number (m), got string 'deep'
# expect: wrong_types.yaml:11: segments[0].glide.yos: must be a whole number, got number 2.5
# expect: wrong_types.yaml:14: segments[0].glide.wing_angle: must be a number (deg), got boolean True
name: types
water_depth: 10.0
limits:
  max_depth: deep
  mission_timeout: 1200
segments:
  - glide:
      yos: 2.5
      top: 2.0
      bottom: 8.0
      wing_angle: yes
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
