description: the VN-100 repeats its last sample for 10 s in a glide climb, wings angled, 5 m down
mission: glide_leg.yaml
strike: {phase: glide_climb, depth: 5.0}
fault: {device: imu, fault: freeze, duration: 10.0}
expect: {cause: frozen, latch_within: 10, surface_within: 240}
