# Every fault of the plant's and the emulators' vocabulary, striking in every phase kind, for
# good, 2 s after the phase begins: which ones fail to bring the buoy up in time (lost), and
# with which cause does the supervisor abort? 17 faults x 11 phases = 187 runs.
name: faults-by-phase
description: every fault in every phase kind of missions/every_phase.yaml
seed: 3
runs: 1
missions: [missions/every_phase.yaml]
vary:
  fault.kind:
    grid: [hull.leak, depth.unplug, imu.unplug, hull.unplug, wing.unplug, ballast.unplug,
           depth.silence, imu.silence, hull.silence, wing.silence, ballast.silence,
           mission.silence, safety.silence, imu.freeze, wing.overload, ballast.stall,
           plant.flood]
  fault.phase:
    grid: [self_test, descent, park, profile_descent, ascent, surface, mode_switch,
           glide_dive, inflect, glide_climb, hold]
  fault.delay: 2.0        # s after the phase begins
measure: [duration, time_to_surface_after_abort, max_depth, first_failing_check, energy_J]
