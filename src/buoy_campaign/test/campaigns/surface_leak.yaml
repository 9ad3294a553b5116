# One run: a leak in the self test, at the surface, where the buoy starts.
name: surface-leak
missions: [short_hold.yaml]
vary:
  fault.kind: hull.leak
  fault.phase: self_test
