description: >
  the safety supervisor is SIGKILLed in a glide dive, wings angled, 4 m down; the launcher
  respawns it, the new supervisor takes the mission's plan and start, arms again and
  forwards the mission's commands, and the mission completes (the drivers' dead-man may
  trip in the gap and is released by the new supervisor's first command)
mission: missions/glide_one_yo.yaml
strike: {phase: glide_dive, depth: 4.0}
fault: {kill: safety}
expect: {complete: true, complete_within: 400}
