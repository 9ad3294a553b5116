#!/usr/bin/env python3
"""
``./buoy identify`` on a demo-length bag: reading the bag and fitting the model.

A simulated trial (buoy_identify.validation.fly_trial: the demo mission flown on the campaign
engine on a plant 20 mL mis-trimmed with 30 % more drag, the sensors' noise and rates) is
written as a bag once; the figures are the wall time of reading its signals and of the whole
identification, each beside one simulation of the record's segments with the plant's RK4 (the
unit the fit is made of), measured in the same run. Fails if the trim is off its truth by more
than 1 mL or the drag by more than 2 % (a sixth of what the controllers need; the intervals'
coverage is the tests' and ``validate``'s to check, a 95 % interval misses one time in twenty).
"""
import pathlib
import sys
import tempfile
import time

from buoy_identify.fit import identify, PlantModel, simulate, UNKNOWNS
from buoy_identify.series import read_record
from buoy_identify.validation import demo_mission, fly_trial, NEUTRAL_HULL, write_trial_bag
from buoy_log.reader import BagReader
from report import LOWER, report

REPEATS = 3        # the identification is timed this many times; the best run counts
CHECK = (1e-6, 0.02 * 1.69)   # trim within 1 mL, drag within 2 %: a sixth of "enough"


def main():
    """Report the identification's time beside one simulation of the record; 1 on a miss."""
    truth, trial = fly_trial(demo_mission(), {
        'vehicle.hull_volume': NEUTRAL_HULL + 20e-6,
        'hydrodynamics.sphere_drag_factor': 1.3 * 1.3})
    with tempfile.TemporaryDirectory() as directory:
        bag = pathlib.Path(directory) / 'bag'
        write_trial_bag(bag, demo_mission(), trial)
        started = time.perf_counter()
        record = read_record(BagReader(bag))
        reading = time.perf_counter() - started
        walls, result = [], None
        for _ in range(REPEATS):
            started = time.perf_counter()
            result = identify(record)
            walls.append(time.perf_counter() - started)
    model = PlantModel()
    started = time.perf_counter()
    for segment in result.segments:
        simulate(model, segment, model.paper)
    one = time.perf_counter() - started
    span = record.span[1] - record.span[0]
    report('identify', f'read the signals of a {span:.0f} s demo bag', reading * 1e3, 'ms',
           'one simulation of its segments', one * 1e3, LOWER, goal='well under a second')
    report('identify', f'identify from that bag ({len(UNKNOWNS)} unknowns, '
           f'{len(result.segments)} segments)', min(walls) * 1e3, 'ms',
           'one simulation of its segments', one * 1e3, LOWER, goal='a few seconds',
           note=f'best of {REPEATS}; {result.evaluations} simulations of the record')
    wrong = [u.name for j, u in enumerate(UNKNOWNS[:2])
             if result.estimate[j] is None or abs(result.estimate[j] - truth[j]) > CHECK[j]]
    if wrong:
        print(f'the estimate is off the truth: {", ".join(wrong)}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
