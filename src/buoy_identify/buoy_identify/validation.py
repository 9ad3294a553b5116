"""
Identification where the truth is known: perturbed plants fly the demo mission on the engine.

:func:`fly_trial` flies a mission on buoy_campaign's engine (the mission machine, the
supervisor, the drivers, the emulated servo and pump and the plant at their nodes' rates, the
sensors at their drivers' rates with their noise and quantisation) and writes its bag with
buoy_campaign's ``bag.py``, the sensor topics carrying what the sensors read.

``validate [--out DIR] [--cases NAME...]`` flies the demo mission (buoy_control's
``tank_demo.yaml``) on the paper's plant and on each perturbed one (:data:`CASES`), writes each
bag, identifies from it and prints, per case and unknown, the truth, the estimate with its 95 %
interval and whether the interval covers the truth. Exit status 0 only when every interval
covers its truth.
"""
import argparse
import pathlib
import sys
import tempfile

from ament_index_python.packages import get_package_share_directory
from buoy_campaign.bag import write_run_bag
from buoy_campaign.engine import fly, RunSpec
from buoy_control.mission import load_mission_file
from buoy_log.reader import BagReader
from buoy_model import load_parameters

from .fit import identify, PlantModel, UNKNOWNS
from .series import read_record

PAPER = load_parameters()
NEUTRAL_HULL = PAPER['vehicle.mass'] / PAPER.reference_density   # m^3, neutral at zero ballast
CASES = {
    'paper': {},
    'drag+30%': {'hydrodynamics.sphere_drag_factor': 1.3 * 1.3},
    'trim+20mL': {'vehicle.hull_volume': NEUTRAL_HULL + 20e-6},
    'added_mass-15%': {'vehicle.sphere_added_mass_coefficient': 0.5 * 0.85},
    'lift-20%': {'hydrodynamics.lift_factor': 0.8},
    'trim+20mL,cut': {'vehicle.hull_volume': NEUTRAL_HULL + 20e-6},
}
CUT_FRACTION = 0.4      # of the mission's duration, for the case named ',cut'


def demo_mission():
    """Return the path of buoy_control's demo mission (``tank_demo.yaml``)."""
    return (pathlib.Path(get_package_share_directory('buoy_control')) / 'missions'
            / 'tank_demo.yaml')


def fly_trial(mission, overrides, seed=1):
    """
    Fly the mission file on a plant with ``overrides`` on the engine.

    Returns (truth of the unknowns SI, the RunResult, with its trajectory and readings).
    """
    result = fly(RunSpec(str(mission), seed=seed, plant_overrides=overrides,
                         keep_trajectory=True, keep_readings=True))
    return PlantModel(load_parameters(overrides=overrides)).paper, result


def write_trial_bag(bag, mission, result, until=None):
    """Write a flown trial's bag (up to ``until`` s; None: all), sensors as they read."""
    write_run_bag(bag, result.trajectory, result.events, load_mission_file(str(mission)).name,
                  result.cause or '', readings=result.readings, until=until)


def run_case(name, overrides, mission, directory):
    """Fly, write, read and identify one case; returns (truth values SI, Identification)."""
    truth, result = fly_trial(mission, overrides, seed=len(name))
    until = result.measures['duration'] * CUT_FRACTION if name.endswith(',cut') else None
    bag = pathlib.Path(directory) / name.replace(',', '_').replace('%', 'pc')
    write_trial_bag(bag, mission, result, until)
    return truth, identify(read_record(BagReader(bag)))


def table(rows):
    """Return the validation table: one line per case and unknown."""
    lines = [f"{'case':<16} {'parameter':<31} {'truth':>8} {'estimate':>9} "
             f"{'95 % interval':>16} {'covered':>8}"]
    for name, truth, result in rows:
        for j, unknown in enumerate(UNKNOWNS):
            shown = unknown.shown
            estimate = result.estimate[j]
            if estimate is None:
                lines.append(f'{name:<16} {unknown.name:<31} {truth[j] * shown:>8.3f} '
                             f"{'-':>9} {'not identified':>16} {'-':>8}")
                continue
            half = result.half_width[j]
            covered = abs(estimate - truth[j]) <= half
            lines.append(f'{name:<16} {unknown.name:<31} {truth[j] * shown:>8.3f} '
                         f'{estimate * shown:>9.3f} {"+-" + format(half * shown, ".3f"):>16} '
                         f"{'yes' if covered else 'NO':>8}")
        lines.append(f'{name:<16} ({result.seconds:.1f} s, {len(result.segments)} segments, '
                     f'depth RMS {result.rms["depth"][1] * 100:.1f} cm)')
    return '\n'.join(lines)


def main(argv=None):
    """Fly every case, identify, print the table; exit 1 when an interval misses its truth."""
    parser = argparse.ArgumentParser(prog='validate', description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', help='directory for the bags (default: a temporary one)')
    parser.add_argument('--cases', nargs='+', choices=list(CASES), default=list(CASES))
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as temporary:
        directory = pathlib.Path(args.out or temporary)
        directory.mkdir(parents=True, exist_ok=True)
        rows = []
        for name in args.cases:
            truth, result = run_case(name, CASES[name], demo_mission(), directory)
            rows.append((name, truth, result))
            print(table([rows[-1]]), flush=True)
    print('\n' + table(rows))
    missed = [name for name, truth, result in rows for j, e in enumerate(result.estimate)
              if e is not None and abs(e - truth[j]) > result.half_width[j]]
    return 1 if missed else 0


if __name__ == '__main__':
    sys.exit(main())
