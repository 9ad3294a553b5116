# The tank demo (buoy_control/missions/tank_demo.yaml) over currents and trim errors: which
# of them still complete the Argo profile, the three yos and the ascent?
name: tank-demo-sea
description: the tank demo over uniform currents and trim errors, three seeds each
seed: 1
runs: 3
missions: [tank_demo.yaml]
vary:
  plant.environment.current: {grid: [0.0, 0.02, 0.05, 0.1]}   # m/s along the initial heading
  perturb.trim: {grid: [-2.0e-5, 0.0, 2.0e-5]}                # m^3 of mis-trim, + heavy (20 mL)
