description: >
  the hull's leak contact gets wet on the way down to park, 1.5 m down (the demo mission:
  its descent reaches 2.5 m before the park's pump lead; argo_cycle's only 1.6 m)
mission: tank_demo.yaml
strike: {phase: descent, depth: 1.5}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 180}
