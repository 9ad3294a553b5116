description: the mission node is SIGKILLed mid-hold; the supervisor misses its heartbeat
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.5}
fault: {kill: mission}
expect: {cause: heartbeat_lost, latch_within: 10, surface_within: 120}
