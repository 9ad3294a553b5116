# expect: timeout_too_short.yaml:14: segments[0].argo_profile.timeouts.descent: 10 s is shorter than the
# expect: timeout_too_short.yaml:14: segments[0].argo_profile.timeouts.ascent: 20 s is shorter than the
# expect: timeout_too_short.yaml:6: limits.mission_timeout: 100 s is shorter than the
name: hurry
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 100}
segments:
  - argo_profile:
      park_depth: 3.0
      park_time: 30
      profile_depth: 8.0
      descent_buoyancy: 0.1
      ascent_rate: 0.1
      timeouts: {descent: 10, ascent: 20}
