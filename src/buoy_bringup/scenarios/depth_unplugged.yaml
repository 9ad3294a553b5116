description: the depth transmitter's serial port disappears for 8 s mid-hold
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.5}
fault: {device: depth, fault: unplug, duration: 8.0}
expect: {cause: stale, latch_within: 10, surface_within: 120}
