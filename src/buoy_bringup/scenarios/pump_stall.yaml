description: the ballast pump jams while it pumps towards the hold's transit buoyancy
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.0}
fault: {device: ballast, fault: stall, duration: 10.0}
expect: {cause: actuator_fault, latch_within: 20, surface_within: 150}
