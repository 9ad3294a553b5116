# The tank demo (buoy_control/missions/tank_demo.yaml) over currents and trim errors: which
# of them still complete the Argo profile, the three yos and the ascent?
name: tank-demo-sea
description: the tank demo over uniform currents and trim errors, three seeds each
seed: 1
runs: 3
missions: [tank_demo.yaml]
vary:
  plant.environment.current: {grid: [0.0, 0.02, 0.05, 0.1]}   # m/s along the initial heading
  # trim error -20 (light), 0, +20 mL (heavy): the displaced volume of the 14.7 kg hull at
  # 1025 kg/m^3 (14.34146 L) plus 20 mL, exactly, minus 20 mL
  plant.vehicle.hull_volume: {grid: [0.01436146, 0.01434146, 0.01432146]}   # m^3
