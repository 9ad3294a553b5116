# expect: unknown_key.yaml:8: segments[0].argo_profile.park_dept: unknown key
# expect: unknown_key.yaml:8: segments[0].argo_profile.park_depth: missing (required)
name: typo
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 1200}
segments:
  - argo_profile:
      park_dept: 3.0
      park_time: 60
      profile_depth: 8.0
