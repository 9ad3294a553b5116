#!/usr/bin/env python3
"""
``./buoy bench [NAME...]``: run the benchmarks, write one report (a tool, not installed).

Each ``benchmarks/bench_NAME.py`` runs in its own process and reports its figures through
``benchmarks/report.py`` (each beside a reference measured in the same run). With no NAME
every benchmark runs. The figures of this run go to ``bench/results.json`` and, as a table,
to ``bench/results.txt`` (also printed). The exit status is non-zero if any benchmark failed.
"""
import datetime
import importlib.util
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
COLUMNS = (('benchmark', 'benchmark'), ('figure', 'name'), ('value', 'value'),
           ('unit', 'unit'), ('reference', 'reference'), ('ref. value', 'reference_value'),
           ('ratio', 'ratio'), ('goal', 'goal'))


def load_report_module(folder: pathlib.Path):
    """benchmarks/report.py: the figure format the benchmarks and this runner share."""
    spec = importlib.util.spec_from_file_location('report', folder / 'report.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_benchmark(report, name: str, script: pathlib.Path) -> tuple:
    """Run one benchmark script; returns (its run record, its figures)."""
    with tempfile.NamedTemporaryFile(prefix=f'bench-{name}-', suffix='.jsonl') as figures_file:
        env = dict(os.environ, **{report.FIGURES_ENV: figures_file.name})
        start = time.monotonic()
        status = subprocess.run([sys.executable, str(script)], env=env).returncode
        seconds = time.monotonic() - start
        lines = pathlib.Path(figures_file.name).read_text().splitlines()
    figures = [json.loads(line) for line in lines if line.strip()]
    return {'name': name, 'exit_status': status, 'seconds': round(seconds, 1),
            'figures': len(figures)}, figures


def table(report, figures: list) -> str:
    """Return the figures as an aligned plain-text table."""
    def cell(entry, key):
        value = entry[key]
        if key == 'ratio':
            return f'{value:.3g}'
        return report.format_value(value) if isinstance(value, float) else str(value)

    rows = [[title for title, _ in COLUMNS]]
    rows += [[cell(entry, key) for _, key in COLUMNS] for entry in figures]
    widths = [max(len(row[i]) for row in rows) for i in range(len(COLUMNS))]
    numeric = {'value', 'ref. value', 'ratio'}
    lines = []
    for row in rows:
        cells = [text.rjust(width) if COLUMNS[i][0] in numeric else text.ljust(width)
                 for i, (text, width) in enumerate(zip(row, widths))]
        lines.append('  '.join(cells).rstrip())
    lines.insert(1, '  '.join('-' * width for width in widths))
    return '\n'.join(lines)


def write_report(report, directory: pathlib.Path, runs: list, figures: list) -> pathlib.Path:
    """Write results.json and results.txt into ``directory``; returns the JSON path."""
    directory.mkdir(parents=True, exist_ok=True)
    results = {
        'created': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'machine': {'cpus': os.cpu_count(), 'python': platform.python_version(),
                    'platform': platform.platform(),
                    'load_average_1min': round(os.getloadavg()[0], 2)},
        'benchmarks': runs,
        'figures': figures,
    }
    path = directory / 'results.json'
    path.write_text(json.dumps(results, indent=2) + '\n')
    (directory / 'results.txt').write_text(table(report, figures) + '\n')
    return path


def main(argv=None) -> int:
    """Run the named benchmarks (all without a name) and write the report."""
    names = sys.argv[1:] if argv is None else argv
    folder = REPO / 'benchmarks'
    available = {p.stem.removeprefix('bench_'): p for p in sorted(folder.glob('bench_*.py'))}
    unknown = [n for n in names if n not in available]
    if unknown:
        print(f"buoy bench: unknown benchmark {', '.join(unknown)}; "
              f"available: {', '.join(available)}", file=sys.stderr)
        return 2
    report = load_report_module(folder)
    runs, figures = [], []
    for name in names or list(available):
        print(f'=== bench {name} ===', flush=True)
        run, found = run_benchmark(report, name, available[name])
        runs.append(run)
        figures += found
    path = write_report(report, REPO / 'bench', runs, figures)
    print(f'\n{table(report, figures)}\n\nbuoy bench: {len(figures)} figures in {path}')
    failed = [run['name'] for run in runs if run['exit_status'] != 0]
    if failed:
        print(f"buoy bench: failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
