# Six short runs: two currents (a grid) times three runs, a random trim error and a random
# hold depth; one strike of a leak, its delay drawn.
name: tiny
seed: 11
runs: 3
missions: [short_hold.yaml]
vary:
  plant.environment.current: {grid: [0.0, 0.05]}
  mission.segments[0].hold.depth: {uniform: [1.2, 1.8]}
  plant.hydrodynamics.sphere_drag_factor: {normal: [1.3, 0.1]}
  fault.kind: {choice: [none, hull.leak]}
  fault.phase: hold
  fault.delay: {uniform: [0.0, 3.0]}
  fault.duration: 4.0
measure: [duration, max_depth, park_rms, energy_J, time_to_surface_after_abort,
          first_failing_check]
