description: the hull's leak contact gets wet in a glide dive, wings angled, 5 m down
mission: glide_leg.yaml
strike: {phase: glide_dive, depth: 5.0}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 240}
