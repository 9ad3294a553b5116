# The glide leg's sensitivity to the wing angle and the net buoyancy: the paper's Figures 10
# (alpha_w in 10..50 deg) and 11 (m0 in 0.1..0.5 kg, the same on the dive and the climb) as
# outcome tables, with the glide angle, distance and yos per level. A full grid: 25 points.
name: glide-sensitivity
description: glide_leg.yaml over the wing angle and the net buoyancy (paper, Figs. 10 and 11)
seed: 2
runs: 1
missions: [glide_leg.yaml]
vary:
  mission.segments[0].glide.wing_angle: {grid: [10, 20, 30, 40, 50]}            # deg
  mission.segments[0].glide.dive_buoyancy:                                      # kg
    grid: [0.1, 0.2, 0.3, 0.4, 0.5]
    also:                      # the climb takes the same value (a block list: the key has [])
      - mission.segments[0].glide.climb_buoyancy
measure: [duration, glide_angle, distance, yos, energy_J, max_depth]
