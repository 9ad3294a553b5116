description: the hull's leak contact gets wet mid-hold
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.5}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 120}
