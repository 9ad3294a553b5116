"""
``./buoy campaign FILE``: fly a campaign's runs headless and write its outputs (no ROS graph).

Usage: ``campaign FILE [--run N] [--workers N | --dask tcp://HOST:PORT] [--out DIR]
[--trajectories]``. Exit 0 when every run was flown (whatever its outcome), 1 when a run
raised, 2 for a bad campaign file or bad arguments.
"""
import argparse
import datetime
import os
import pathlib
import shutil
import sys

from tqdm import tqdm
import yaml

from . import outputs, runner
from .campaign_file import CampaignError, load_campaign_file

EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE = 0, 1, 2


def campaign_path(name):
    """Return a campaign file's path: as given, else a shipped campaign of that name."""
    if os.path.exists(name):
        return name
    try:
        from ament_index_python.packages import get_package_share_directory
        shipped = os.path.join(get_package_share_directory('buoy_campaign'), 'campaigns')
    except (ImportError, LookupError):
        return name
    for candidate in (name, name + '.yaml'):
        if os.path.isfile(os.path.join(shipped, candidate)):
            return os.path.join(shipped, candidate)
    return name


def output_directory(args):
    """``--out``, else ``runs/campaign-<date>-<time>`` in the repository (or here)."""
    if args.out:
        return pathlib.Path(args.out)
    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    suffix = f'-run{args.run}' if args.run is not None else ''
    return pathlib.Path(os.environ.get('BUOY_REPO', '.')) / 'runs' / f'campaign-{stamp}{suffix}'


def describe_run(run):
    """One line naming a run so that it can be flown again alone."""
    factors = ', '.join(f'{key}={value}' for key, value in run.factors.items())
    return f'run {run.index} (seed {run.seed}{", " if factors else ""}{factors})'


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        prog='campaign', description='Fly a campaign file headless: many missions, faults and '
        'seas, on every core or a Dask cluster; tables, trajectories and plots.')
    parser.add_argument('file', help='campaign file (YAML; see the buoy_campaign README), or '
                        'the name of a shipped one')
    parser.add_argument('--run', type=int, metavar='N',
                        help='fly run N alone (as in the results table) and write its bag')
    where = parser.add_mutually_exclusive_group()
    where.add_argument('--workers', type=int, metavar='N',
                       help='processes on this machine (default: one per core)')
    where.add_argument('--dask', metavar='ADDRESS',
                       help="a Dask scheduler's address, e.g. tcp://10.0.0.5:8786")
    parser.add_argument('--out', metavar='DIR', help='output directory (must not exist)')
    parser.add_argument('--trajectories', action='store_true',
                        help="also write each run's trajectory (NetCDF, trajectories/)")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error('--workers must be at least 1')
    return args


def main(argv=None):
    """Entry point of ``./buoy campaign``."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    args.file = campaign_path(args.file)
    try:
        campaign = load_campaign_file(args.file)
    except CampaignError as error:
        print('\n'.join(error.lines()), file=sys.stderr)
        return EXIT_USAGE
    if args.run is not None and not 0 <= args.run < campaign.size:
        print(f'{args.file}: --run {args.run}: the campaign has runs 0..{campaign.size - 1}',
              file=sys.stderr)
        return EXIT_USAGE
    out = output_directory(args)
    if out.exists():
        print(f'{out}: already exists; choose another --out', file=sys.stderr)
        return EXIT_USAGE
    out.mkdir(parents=True)
    shutil.copyfile(args.file, out / 'campaign.yaml')
    runs = [campaign.run(args.run)] if args.run is not None else campaign.expand()
    keep = args.trajectories or args.run is not None
    print(f'campaign {campaign.name}: {len(runs)} of {campaign.size} runs -> {out}',
          file=sys.stderr)
    failed = []
    by_index = {run.index: run for run in runs}
    bar = tqdm(total=len(runs), unit='run', file=sys.stderr, disable=not sys.stderr.isatty())

    if args.trajectories:
        (out / 'trajectories').mkdir()

    def on_result(outcome):
        bar.update()
        if args.trajectories and outcome.trajectory:
            outputs.write_trajectory(out / 'trajectories' / f'run-{outcome.index:05d}.nc',
                                     campaign, by_index[outcome.index], outcome.trajectory,
                                     outcome.events)
        if args.run is None:
            outcome.trajectory = None      # written: a large campaign keeps only its table
        if outcome.error is not None:
            failed.append(outcome.index)
            bar.write(f'FAILED {describe_run(by_index[outcome.index])}: {outcome.row["cause"]}'
                      f'\n  rerun alone: ./buoy campaign {args.file} --run {outcome.index}',
                      file=sys.stderr)

    client = None
    try:
        if args.dask:
            from distributed import Client
            client = Client(args.dask)
        results = runner.fly_runs(runs, workers=args.workers, client=client,
                                  keep_trajectories=keep, on_result=on_result)
    finally:
        bar.close()
        if client is not None:
            client.close()
    write_outputs(campaign, runs, results, out, args)
    for index in failed:
        print(f'{out / "errors" / f"run-{index:05d}.txt"}: the traceback of run {index}',
              file=sys.stderr)
    return EXIT_RUN_FAILED if failed else EXIT_OK


def write_outputs(campaign, runs, results, out, args):
    """Write the results and outcome tables, the bag of ``--run`` N, and the plots."""
    frame = outputs.results_frame(campaign, results)
    paths = outputs.write_results(frame, out)
    table = outputs.outcome_tables(campaign, frame)
    (out / 'outcomes.txt').write_text(table + '\n', encoding='utf-8')
    errors = [r for r in results if r.error is not None]
    if errors:
        (out / 'errors').mkdir()
        for result in errors:
            (out / 'errors' / f'run-{result.index:05d}.txt').write_text(result.error)
    flown = [(run, result) for run, result in zip(runs, results) if result.trajectory]
    if flown:
        from .bag import write_run_bag
        run, result = flown[0]
        if run.mission_text is None:
            with open(run.spec.mission, encoding='utf-8') as stream:
                text = stream.read()
        else:
            text = run.mission_text
        write_run_bag(out / 'bag', result.trajectory, result.events,
                      str(yaml.safe_load(text).get('name', '')), result.row.get('cause', ''))
    plots = out / 'plots'
    plots.mkdir()
    outputs.plot_envelopes(campaign, frame, results, plots / 'depth_envelopes.png',
                           runner.ENVELOPE_STEP)
    outputs.plot_histograms(campaign, frame, plots / 'measures.png')
    outputs.plot_outcomes(campaign, frame, plots / 'outcomes.png')
    print(table)
    print(f'results: {", ".join(str(p) for p in paths)}; plots: {plots}'
          + (f'; bag: {out / "bag"}' if (out / 'bag').exists() else ''))


if __name__ == '__main__':
    sys.exit(main())
