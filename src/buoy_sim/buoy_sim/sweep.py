"""
``sweep``: steady glides and dives from rest for a grid of wing angles and net buoyancies.

Example: ``sweep --alpha-w 10 20 30 40 50 --m0 0.3 --depth 10 --json out.json --plots figs``
"""
import argparse
import json
import math
from pathlib import Path
import sys

from buoy_model import Dynamics, load_parameters, ParameterError
from buoy_model.hydrodynamics import CoefficientTableError
import numpy as np
from tqdm import tqdm

# Slowest dive considered before giving up, as a multiple of the steady-glide time.
TIME_LIMIT_FACTOR = 20.0


def parse_args(argv):
    """Parse the command line of ``sweep``."""
    parser = argparse.ArgumentParser(
        prog='sweep', description='Steady glide and dive-from-rest figures of the buoy for '
        'every (alpha_w, m0) pair; negative m0 climbs from --depth to the surface.')
    parser.add_argument('--alpha-w', type=float, nargs='+', required=True, metavar='DEG',
                        help='wing rotation angles, degrees in [-90, 90]')
    parser.add_argument('--m0', type=float, nargs='+', required=True, metavar='KG',
                        help='net buoyancy masses, kg (positive dives, negative climbs)')
    parser.add_argument('--depth', type=float, default=10.0, metavar='M',
                        help='depth of the dive from rest at the surface, m (default 10)')
    parser.add_argument('--params', type=Path, metavar='YAML',
                        help='parameter file overriding the defaults key by key')
    parser.add_argument('--json', type=Path, metavar='PATH', help='write the results here')
    parser.add_argument('--plots', type=Path, metavar='DIR', help='write PNG figures here')
    args = parser.parse_args(argv)
    for value in args.alpha_w:
        if not -90.0 <= value <= 90.0:
            parser.error(f'--alpha-w {value:g}: must lie in [-90, 90] degrees')
    for value in args.m0:
        if value == 0.0 or abs(value) > 5.0:
            parser.error(f'--m0 {value:g}: must be non-zero and within [-5, 5] kg')
    if not args.depth > 0.0:
        parser.error(f'--depth {args.depth:g}: must be positive')
    return args


def dive_from_rest(dynamics, wing_angle, m0, depth, steady_vertical_speed):
    """
    Integrate from rest: down from the surface (m0 > 0) or up from ``depth`` (m0 < 0).

    Returns the solver result, ending when the centre reaches the other end.
    """
    top = dynamics.radius
    start, goal = (top, depth) if m0 > 0 else (depth, top)

    def arrived(_t, s):
        return s[1] - goal
    arrived.terminal = True

    t_limit = TIME_LIMIT_FACTOR * abs(goal - start) / max(steady_vertical_speed, 1e-3) + 60.0
    return dynamics.simulate([0.0, start, 0.0, 0.0, 0.0, 0.0], wing_angle,
                             dynamics.ballast_volume_for(m0), t_limit, events=[arrived],
                             max_step=0.1)


def run_case(dynamics, alpha_w_deg, m0, depth):
    """One (alpha_w, m0) pair: the JSON record and the time series for the plots."""
    wing_angle = math.radians(alpha_w_deg)
    glide = dynamics.steady_glide(wing_angle, m0)
    result = dive_from_rest(dynamics, wing_angle, m0, depth, abs(glide.heave))
    arrived = result.status == 1
    record = {
        'alpha_w_deg': alpha_w_deg,
        'm0_kg': m0,
        'speed_mps': glide.speed,
        'forward_mps': glide.forward,
        'heave_mps': glide.heave,
        'glide_angle_deg': math.degrees(glide.glide_angle),
        'pitch_deg': math.degrees(glide.theta),
        'angle_of_attack_deg': math.degrees(glide.angle_of_attack),
        'range_per_10m_m': 10.0 * abs(glide.forward) / abs(glide.heave),
        'x_at_depth_m': float(result.y[0, -1]) if arrived else None,
        't_at_depth_s': float(result.t[-1]) if arrived else None,
    }
    return record, series(dynamics, wing_angle, m0, result)


def series(dynamics, wing_angle, m0, result):
    """Time series of the transient in the paper's quantities (inertial velocities etc.)."""
    volume = dynamics.ballast_volume_for(m0)
    t = result.t
    states = result.y.T
    rates = np.array([dynamics.derivatives(s, wing_angle, volume) for s in states])
    loads = [dynamics.loads(s, wing_angle, volume) for s in states]
    return {
        't': t, 'x': states[:, 0], 'z': states[:, 1],
        'forward': rates[:, 0], 'heave': rates[:, 1],
        'pitch': np.degrees(states[:, 2]), 'q': np.degrees(states[:, 5]),
        'force_x': np.array([f.force_x for f in loads]),
        'force_z': np.array([f.force_z for f in loads]),
        'moment': np.array([f.moment for f in loads]),
    }


def write_plots(directory, cases):
    """Figures in the spirit of the paper's Figs. 9-11: time series and X-Z trajectories."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    directory.mkdir(parents=True, exist_ok=True)
    panels = [('forward', 'forward velocity dX/dt (m/s)'),
              ('heave', 'heave velocity dZ/dt, down + (m/s)'),
              ('pitch', 'pitch angle theta, nose-down + (deg)'),
              ('q', 'angular velocity q (deg/s)'),
              ('force_x', 'total force F_x (N)'),
              ('moment', 'total pitch moment M (N m)')]
    figure, axes = plt.subplots(3, 2, figsize=(12, 11), sharex=True)
    for axis, (key, label) in zip(axes.flat, panels):
        for name, data in cases:
            axis.plot(data['t'], data[key], label=name, linewidth=1.2)
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
    for axis in axes[-1]:
        axis.set_xlabel('time (s)')
    axes[0, 0].legend(fontsize=8)
    figure.suptitle('Dive from rest: dynamic responses')
    figure.tight_layout()
    figure.savefig(directory / 'time_series.png', dpi=110)
    plt.close(figure)

    figure, axis = plt.subplots(figsize=(8, 6))
    for name, data in cases:
        axis.plot(data['x'], data['z'], label=name, linewidth=1.5)
    axis.invert_yaxis()
    axis.set_xlabel('horizontal displacement X (m)')
    axis.set_ylabel('depth Z (m)')
    axis.set_aspect('equal', adjustable='datalim')
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize=8)
    axis.set_title('Motion trajectories')
    figure.tight_layout()
    figure.savefig(directory / 'trajectories.png', dpi=110)
    plt.close(figure)


def format_table(records):
    """Return the sweep records as a fixed-width text table with units."""
    header = (f'{"alpha_w":>7} {"m0":>6} {"speed":>6} {"fwd":>6} {"heave":>6} {"glide":>6} '
              f'{"pitch":>6} {"AoA":>6} {"R/10m":>6} {"x@d":>7} {"t@d":>7}')
    lines = [header, '(deg)   (kg)   (m/s)  (m/s)  (m/s)  (deg)  (deg)  (deg)  (m)    (m)     (s)']

    def number(value, width, digits):
        return f'{value:{width}.{digits}f}' if value is not None else ' ' * (width - 1) + '-'
    for r in records:
        lines.append(' '.join([
            number(r['alpha_w_deg'], 7, 1), number(r['m0_kg'], 6, 2),
            number(r['speed_mps'], 6, 3), number(r['forward_mps'], 6, 3),
            number(r['heave_mps'], 6, 3), number(r['glide_angle_deg'], 6, 1),
            number(r['pitch_deg'], 6, 2), number(r['angle_of_attack_deg'], 6, 1),
            number(r['range_per_10m_m'], 6, 2), number(r['x_at_depth_m'], 7, 2),
            number(r['t_at_depth_s'], 7, 1)]))
    return '\n'.join(lines)


def sweep(dynamics, alpha_w_values, m0_values, depth, progress=False):
    """All records and time series; the bottom is moved below ``depth`` (open water)."""
    water_depth = max(dynamics.params['environment.water_depth'], depth + 4.0 * dynamics.radius)
    open_water = dynamics.with_parameters(water_depth=water_depth)
    pairs = [(a, m) for m in m0_values for a in alpha_w_values]
    records, cases = [], []
    for alpha_w, m0 in tqdm(pairs, file=sys.stderr, disable=not progress, unit='case'):
        record, data = run_case(open_water, alpha_w, m0, depth)
        records.append(record)
        cases.append((f'alpha_w {alpha_w:g} deg, m0 {m0:g} kg', data))
    return records, cases


def main(argv=None):
    """Run the sweep command; return the exit status (2 on bad parameters)."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        dynamics = Dynamics(load_parameters(args.params))
    except (ParameterError, CoefficientTableError, OSError) as error:
        print(f'sweep: {error}', file=sys.stderr)
        return 2
    n_cases = len(args.alpha_w) * len(args.m0)
    records, cases = sweep(dynamics, args.alpha_w, args.m0, args.depth,
                           progress=n_cases >= 4 and sys.stderr.isatty())
    print(format_table(records))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(records, indent=2) + '\n', encoding='utf-8')
    if args.plots:
        write_plots(args.plots, cases)
    return 0


if __name__ == '__main__':
    sys.exit(main())
