description: the VN-100 repeats its last sample for 10 s while the buoy drifts at park, 2.5 m down
mission: argo_cycle.yaml
strike: {phase: park, depth: 2.5}
fault: {device: imu, fault: freeze, duration: 10.0}
expect: {cause: frozen, latch_within: 10, surface_within: 200}
