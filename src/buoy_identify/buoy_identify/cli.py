"""
``./buoy identify BAG [--x CSV] [--out PARAMS.yaml] [--plot PNG] [--params BASE.yaml]``.

Identifies the dynamics model's parameters from a mission bag (see the package README):
prints the table of estimates with their 95 % intervals, what could not be identified and
why, and the identifiability figures; writes the before/after figure and, with ``--out``, a
plant parameters file of the identified values.
"""
import argparse
import datetime
import pathlib
import sys

from buoy_log.reader import BagError, BagReader
from buoy_model import load_parameters, ParameterError

from .fit import CONFIDENCE, IdentificationError, identify, PlantModel, predictions
from .series import read_record, read_track, SeriesError


def format_report(result):
    """Return the table, the unidentified unknowns with their reasons and the checks."""
    confidence = f'{CONFIDENCE * 100:.0f} %'
    lines = [f"  {'parameter':<31} {'paper':>9} {'estimate':>10} "
             f"{confidence + ' interval':>22}  units"]
    for j, unknown in enumerate(result.unknowns):
        shown = unknown.shown
        paper = f'{result.paper[j] * shown:.4g}'
        estimate = result.estimate[j]
        if estimate is None:
            lines.append(f'  {unknown.name:<31} {paper:>9} {"-":>10} {"not identified":>22}  '
                         f'{unknown.unit}')
            continue
        low = (estimate - result.half_width[j]) * shown
        high = (estimate + result.half_width[j]) * shown
        lines.append(f'  {unknown.name:<31} {paper:>9} {estimate * shown:>10.4g} '
                     f'{f"[{low:.4g}, {high:.4g}]":>22}  {unknown.unit}')
    for name, reason in result.reasons.items():
        lines.append(f'  not identified: {name}: {reason}')
    singular = result.singular_values
    lines += ['', '  identifiability (Jacobian of the weighted residuals, each column x the '
              "unknown's scale):",
              '    sensitivity: ' + ', '.join(f'{name} {value:.3f}' for name, value in
                                              result.sensitivity.items()),
              '    singular values: ' + ', '.join(f'{v:.3g}' for v in singular)
              + f'; condition number {singular[0] / max(singular[-1], 1e-300):.3g}']
    strong = [f'{a} / {b} {c:+.2f}' for (a, b), c in result.correlation.items() if abs(c) > 0.5]
    lines.append('    correlations above 0.5: ' + (', '.join(strong) if strong else 'none'))
    fits = ', '.join(f'{name} {before:.4g} -> {after:.4g} {"rad" if name == "pitch" else "m"}'
                     for name, (before, after) in result.rms.items())
    lines += [f'    RMS residual, paper -> identified: {fits}',
              f'    {len(result.segments)} segments, {sum(len(s.times) for s in result.segments)}'
              f' samples per signal, residual autocorrelation inflates the covariance '
              f'x{result.inflation:.2f}; {result.evaluations} simulations of the record in '
              f'{result.seconds:.1f} s']
    return '\n'.join(lines)


def parameter_file_text(result, model, source):
    """Return a plant parameters file (buoy_model's model.yaml form) of the identified keys."""
    changed = result.changed_parameters(model)
    sections = {}
    for key, value in changed.items():
        section, name = key.split('.')
        sections.setdefault(section, []).append((name, value, key))
    intervals = {u.key: (e, h) for u, e, h in
                 zip(result.unknowns, result.estimate, result.half_width) if e is not None}
    lines = [f'# Plant parameters identified by `./buoy identify` from {source}',
             f'# on {datetime.date.today().isoformat()}: only the identified keys; the rest '
             "are buoy_model's config/model.yaml.",
             '# Give it to the sim graph: ./buoy demo --plant-params FILE (buoy_bringup '
             'README).',
             '/**:', '  ros__parameters:']
    for section, entries in sections.items():
        lines.append(f'    {section}:')
        for name, value, key in entries:
            _, half = intervals[key]
            lines.append(f'      {name}: {float(value)!r}   # +- {half:.3g} '
                         f'({CONFIDENCE * 100:.0f} %)')
    return '\n'.join(lines) + '\n'


def plot(result, model, path):
    """Write the measured signals beside the model before and after identification."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    before = predictions(result, model, fitted=False)
    after = predictions(result, model, fitted=True)
    has_x = any(s.x is not None for s in result.segments)
    rows = 3 if has_x else 2
    figure, axes = plt.subplots(rows, 1, figsize=(11, 2.8 * rows), sharex=True)
    for k, segment in enumerate(result.segments):
        first = k == 0
        times = segment.times
        axes[0].plot(times, segment.depth, '.', color='0.6', ms=1.5,
                     label='measured' if first else None)
        axes[0].plot(times, before[k][1], '-', color='tab:red', lw=1,
                     label='paper model' if first else None)
        axes[0].plot(times, after[k][1], '-', color='tab:blue', lw=1,
                     label='identified model' if first else None)
        axes[1].plot(times, segment.pitch * 57.29578, '.', color='0.6', ms=1.5)
        axes[1].plot(times, before[k][2] * 57.29578, '-', color='tab:red', lw=1)
        axes[1].plot(times, after[k][2] * 57.29578, '-', color='tab:blue', lw=1)
        if has_x and segment.x is not None:
            axes[2].plot(times, segment.x, '.', color='0.6', ms=1.5)
            axes[2].plot(times, before[k][3], '-', color='tab:red', lw=1)
            axes[2].plot(times, after[k][3], '-', color='tab:blue', lw=1)
    axes[0].invert_yaxis()
    axes[0].set_ylabel('port depth (m)')
    axes[1].set_ylabel('pitch (deg, nose down)')
    if has_x:
        axes[2].set_ylabel('X from segment start (m)')
    axes[-1].set_xlabel('time from the bag start (s)')
    axes[0].legend(loc='lower right', fontsize=8)
    axes[0].set_title('each segment simulated from its measured start, driven by the '
                      'measured wing and ballast', fontsize=9)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main(argv=None):
    """Parse, identify, report; exit 2 on bad input."""
    parser = argparse.ArgumentParser(prog='./buoy identify', description=__doc__.split('\n\n')[1]
                                     .replace('\n', ' '))
    parser.add_argument('bag', help='bag directory or .mcap file')
    parser.add_argument('--x', metavar='CSV', help='X track (header time,x; s from the bag '
                        'start, m)')
    parser.add_argument('--out', metavar='PARAMS', help='write the identified plant '
                        'parameters file here')
    parser.add_argument('--plot', metavar='PNG', help='before/after figure (default: '
                        'identify.png beside the bag)')
    parser.add_argument('--params', metavar='BASE', help='plant parameters the bag was flown '
                        "with, if not buoy_model's defaults (the paper values)")
    args = parser.parse_args(argv)
    try:
        params = load_parameters(args.params) if args.params else load_parameters()
        track = read_track(args.x) if args.x else None
        reader = BagReader(args.bag)
        record = read_record(reader, track)
        result = identify(record, params)
    except (BagError, SeriesError, IdentificationError, ParameterError) as error:
        print(f'identify: {error}', file=sys.stderr)
        return 2
    model = PlantModel(params)
    for problem in reader.problems:
        print(f'identify: note: {problem}', file=sys.stderr)
    print(f'identify: {args.bag}: {record.span[1] - record.span[0]:.0f} s of record\n')
    print(format_report(result))
    bag = pathlib.Path(args.bag).resolve()
    figure = pathlib.Path(args.plot) if args.plot else bag.parent / 'identify.png'
    plot(result, model, figure)
    print(f'\n  figure: {figure}')
    if args.out:
        pathlib.Path(args.out).write_text(parameter_file_text(result, model, bag.name))
        print(f'  parameters: {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
