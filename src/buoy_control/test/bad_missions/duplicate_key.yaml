# expect: duplicate_key.yaml:4: water_depth: duplicate key (first on line 3)
name: twice
water_depth: 10.0
water_depth: 12.0
limits: {max_depth: 9.0, mission_timeout: 1200}
segments:
  - ascent: {}
