description: the hull's leak contact gets wet in the profile ascent, 4 m down or deeper
mission: argo_cycle.yaml
strike: {phase: ascent, depth: 4.0}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 180}
