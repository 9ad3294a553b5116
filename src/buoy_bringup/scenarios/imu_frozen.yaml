description: the VN-100 keeps streaming but repeats its last sample for 10 s
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.5}
fault: {device: imu, fault: freeze, duration: 10.0}
expect: {cause: frozen, latch_within: 10, surface_within: 120}
