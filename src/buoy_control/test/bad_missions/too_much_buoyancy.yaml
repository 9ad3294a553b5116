# expect: too_much_buoyancy.yaml:11: segments[0].glide.dive_buoyancy: 0.8 kg is more than the tank makes heavy (0.512 kg
# expect: too_much_buoyancy.yaml:12: segments[0].glide.climb_buoyancy: 0.6 kg is more than the tank makes light (0.512 kg
name: heavy
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 5000}
segments:
  - glide:
      yos: 1
      top: 2.0
      bottom: 8.0
      dive_buoyancy: 0.8
      climb_buoyancy: 0.6
      wing_angle: 30
