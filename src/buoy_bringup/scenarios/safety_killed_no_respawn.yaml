description: >
  the safety supervisor is SIGKILLed in a glide dive, wings angled, 4 m down, on a graph
  where nothing respawns it (as on a vehicle whose launcher died too): the drivers hear no
  command for deadman_timeout, go by themselves to the tank's lightest and to Argo, and
  the buoy surfaces with no supervisor to latch anything
mission: missions/glide_one_yo.yaml
graph_overrides: {respawn: {safety: false}}
strike: {phase: glide_dive, depth: 4.0}
fault: {kill: safety}
expect: {deadman: true, surface_within: 150}
