# Four runs; the last gives the wing a chord longer than the exposed span, which the model
# refuses: each value is valid alone, only their combination is not.
name: one-bad-run
missions: [short_hold.yaml]
vary:
  plant.vehicle.span: {grid: [1.4, 0.5]}
  plant.wing.chord: {grid: [0.1, 0.2]}
