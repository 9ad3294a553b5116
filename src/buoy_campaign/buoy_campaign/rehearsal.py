"""
``./buoy mission check FILE...``: validate, print the plan, then rehearse on the engine.

Each file is validated and its plan printed by ``buoy_control``'s offline check
(:func:`buoy_control.cli.check`); a valid one is then flown once on the engine with nominal
parameters (seed 0, no faults) and the predicted timeline printed: every phase's start,
depth at its start, duration and energy, then the outcome, the duration and the energy. A
warning is printed where a phase's timeout, or the mission's, is within WARN_FRACTION of the
predicted time. Exit status 1 if a file is bad or its rehearsal does not complete.
"""
import argparse
import sys

from buoy_control.cli import check
from buoy_control.mission import MissionError
from buoy_control.phases import Phase
import numpy as np

from . import configuration
from .engine import fly, PHASE_NAMES, RunSpec

WARN_FRACTION = 0.2     # a timeout closer than this to the predicted time is a warning


def phase_timeout(mission, plan, segment, phase):
    """Return the timeout (s, 0: none) the machine gives ``phase`` of ``segment``."""
    limits = mission.limits
    fixed = {Phase.SELF_TEST: limits.self_test_timeout, Phase.RECOVERY: limits.recovery_timeout,
             Phase.MODE_SWITCH: limits.mode_switch_timeout}
    if phase in fixed:
        return fixed[phase]
    return plan.timeouts.get((segment, phase), 0.0)


def timeline(mission, plan, result):
    """
    Return the rows (start, phase, depth, duration, energy, timeout) of a rehearsed run.

    Depth at the start and energy (integrated from the power samples) from the trajectory;
    the segment of a phase is counted from the mode switches (each segment begins with one).
    """
    track = result.trajectory
    times, depths, power = track['time'], track['depth'], track['power']
    steps = np.diff(times, append=times[-1])
    entries = [(time, target) for time, _, target, _ in result.events]
    rows, segment = [], -1
    for index, (start, name) in enumerate(entries):
        end = entries[index + 1][0] if index + 1 < len(entries) else result.measures['duration']
        phase = PHASE_NAMES[name]
        if phase == Phase.MODE_SWITCH:
            segment += 1
        inside = (times >= start) & (times < end)
        depth = float(depths[np.searchsorted(times, start, side='left').clip(0, len(times) - 1)])
        energy = float(np.sum(power[inside] * steps[inside]))
        rows.append((start, name, depth, end - start, energy,
                     phase_timeout(mission, plan, max(segment, 0), phase)))
    return rows


def warnings(mission, result, rows):
    """Return the warnings: timeouts within WARN_FRACTION of the predicted times."""
    found = []
    for start, name, _, duration, _, timeout in rows:
        if timeout and duration > (1.0 - WARN_FRACTION) * timeout:
            found.append(f'warning: {name} at {start:.0f} s is predicted to take {duration:.0f} s'
                         f' of its {timeout:g} s timeout')
    limit = mission.limits.mission_timeout
    if result.measures['duration'] > (1.0 - WARN_FRACTION) * limit:
        found.append(f'warning: the mission is predicted to take '
                     f'{result.measures["duration"]:.0f} s of its mission_timeout {limit:g} s')
    return found


def rehearse(path):
    """Fly ``path`` once with nominal parameters; print its timeline; return the exit status."""
    plant_params = configuration.node_parameters('buoy_control',
                                                 'control.yaml')['mission']['plant_params']
    _, mission, plan = configuration.mission_and_plan(path, plant_params)
    result = fly(RunSpec(path, keep_trajectory=True))
    rows = timeline(mission, plan, result)
    print(f'rehearsal on the engine (nominal parameters, seed 0): {mission.name}')
    print(f'{"start s":>8} {"phase":<16} {"depth m":>8} {"duration s":>10} {"energy J":>9}')
    for start, name, depth, duration, energy, _ in rows:
        print(f'{start:8.1f} {name:<16} {depth:8.2f} {duration:10.1f} {energy:9.0f}')
    m = result.measures
    cause = f' ({result.cause})' if result.cause else ''
    print(f'outcome: {result.outcome}{cause} after {m["duration"]:.0f} s, max depth '
          f'{m["max_depth"]:.2f} m, energy {m["energy_J"]:.0f} J (pump {m["energy_pump_J"]:.0f},'
          f' servo {m["energy_servo_J"]:.0f}, hotel {m["energy_hotel_J"]:.0f})')
    for line in warnings(mission, result, rows):
        print(line)
    return 0 if result.outcome == 'complete' else 1


def main(argv=None):
    """Run ``./buoy mission check FILE...``."""
    parser = argparse.ArgumentParser(prog='mission check', description=__doc__.split('\n')[1])
    parser.add_argument('files', nargs='+', metavar='FILE')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    status = 0
    for path in args.files:
        if check([path]):
            status = 1
            continue
        try:
            status = max(status, rehearse(path))
        except MissionError as error:      # the plan's physics refuses what check accepted
            print(error, file=sys.stderr)
            status = 1
    raise SystemExit(status)
