# A short tank mission that flies every phase kind once: self test, an Argo profile
# (descent, park, profile descent, ascent, surface), a mode switch, one yo (glide dive,
# inflect, glide climb), a mode switch back, a hold and the ascent. For the fault campaign.
name: every-phase
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: 1500
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0
segments:
  - argo_profile:
      park_depth: 3.0
      park_time: 20
      profile_depth: 5.0
      surface_time: 5
  - glide:
      yos: 1
      top: 2.0
      bottom: 6.0
      wing_angle: 30
      dive_buoyancy: 0.12
      climb_buoyancy: 0.12
  - hold: {depth: 3.0, duration: 20}
  - ascent: {}
