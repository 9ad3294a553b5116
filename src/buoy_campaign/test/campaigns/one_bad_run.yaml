# Two runs; the second puts the pendulum outside the hull, which the model refuses.
name: one-bad-run
missions: [short_hold.yaml]
vary:
  plant.vehicle.pendulum_offset: {grid: [0.14, 0.2]}
