name: bad
runs: 0
colour: blue
missions: [short_hold.yaml, no_such_mission.yaml]
vary:
  plant.environment.current: {grid: [0.0, 9.0]}
  plant.vehicle.no_such_key: {grid: [1]}
  weather: {grid: [1, 2]}
  perturb.no_such_perturbation: {uniform: [0, 1]}
  plant.vehicle.mass: {uniform: [15, 14]}
  plant.wing.chord: {normal: [0.1, 0.5]}
  plant.vehicle.span: {poisson: [3]}
  fault.kind: {grid: [hull.leak, hull.stall]}
  fault.phase: {grid: [hold, sinking]}
  mission.segments[0].hold.dead_band: {grid: [0.3, 500]}
  mission.segments[3].glide.yos: {grid: [1]}
  plant.vehicle.pendulum_offset: {grid: [0.14, 0.2]}
  perturb.drag: {grid: [0.3, -2.0]}
measure: [duration, happiness]
