description: >
  the hull's leak contact gets wet at the bottom inflection of a glide, 6 m down, the pump
  reversing and the wings still at the diving sign
mission: glide_leg.yaml
strike: {phase: inflect, depth: 6.0}
fault: {device: hull, fault: leak, duration: 4.0}
expect: {cause: leak, latch_within: 10, surface_within: 300}
