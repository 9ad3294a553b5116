description: the hull's leak contact gets wet on the way down to park, 1.5 m down
mission: argo_cycle.yaml
strike: {phase: descent, depth: 1.5}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 180}
