description: the wing servo reports an overload (torque off) mid-hold
mission: hold_at_depth.yaml
strike: {phase: hold, depth: 1.5}
fault: {device: wing, fault: overload, duration: 4.0}
expect: {cause: actuator_fault, latch_within: 10, surface_within: 120}
