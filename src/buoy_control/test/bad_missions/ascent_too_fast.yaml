# expect: ascent_too_fast.yaml:9: segments[0].argo_profile.ascent_rate: 1.5 m/s is faster than the tank allows (at most
name: rocket
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 5000}
segments:
  - argo_profile:
      park_depth: 3.0
      park_time: 30
      ascent_rate: 1.5
      profile_depth: 8.0
