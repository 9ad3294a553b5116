# expect: park_below_max_depth.yaml:10: segments[0].argo_profile.park_depth: 9.5 m is below limits.max_depth 9 m
# expect: park_below_max_depth.yaml:10: segments[0].argo_profile.park_depth: 9.5 m is below profile_depth 8 m
name: too-deep-park
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1200
segments:
  - argo_profile:
      park_depth: 9.5
      park_time: 60
      profile_depth: 8.0
