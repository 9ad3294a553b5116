"""
The one format every benchmark reports in: figures, each beside a reference from the same run.

A benchmark script calls ``report(...)`` once per figure. The figure is printed as a line and,
when the script runs under ``./buoy bench``, appended as one JSON object per line to the file
named by the ``BUOY_BENCH_FIGURES`` environment variable; the runner gathers those lines into
``bench/results.json`` and ``bench/results.txt``. The keys of an entry are documented in
``benchmarks/README.md``.
"""
from dataclasses import asdict, dataclass
import json
import math
import os
import statistics

FIGURES_ENV = 'BUOY_BENCH_FIGURES'
HIGHER = 'higher'
LOWER = 'lower'


@dataclass
class Figure:
    """One measured figure beside the reference (baseline or ceiling) measured in the same run."""

    benchmark: str          # the benchmark script's NAME (benchmarks/bench_NAME.py)
    name: str               # what was measured
    value: float
    unit: str
    reference: str          # what the figure is compared with
    reference_value: float  # same unit as value
    ratio: float            # value / reference_value (NaN if the reference is 0)
    better: str             # 'higher' or 'lower': which way value is better
    goal: str = ''          # the target, in words ('' if none)
    note: str = ''          # how it was measured, when the name does not say it

    def line(self) -> str:
        """Return the figure as one readable line."""
        goal = f'  (goal: {self.goal})' if self.goal else ''
        return (f'{self.name}: {format_value(self.value)} {self.unit}  vs {self.reference} '
                f'{format_value(self.reference_value)} {self.unit}  ratio {self.ratio:.3g}{goal}')


def format_value(value: float) -> str:
    """Format a value with about four significant digits, no exponent for ordinary ones."""
    if not math.isfinite(value):
        return str(value)
    if value == 0 or 1e-3 <= abs(value) < 1e6:
        return f'{value:.4g}' if abs(value) < 1e4 else f'{value:.0f}'
    return f'{value:.3e}'


def report(benchmark: str, name: str, value: float, unit: str, reference: str,
           reference_value: float, better: str, goal: str = '', note: str = '') -> Figure:
    """Print one figure and hand it to the runner; returns the Figure."""
    if better not in (HIGHER, LOWER):
        raise ValueError(f"better must be '{HIGHER}' or '{LOWER}', got {better!r}")
    value, reference_value = float(value), float(reference_value)
    ratio = value / reference_value if reference_value else math.nan
    figure = Figure(benchmark, name, value, unit, reference, reference_value, ratio, better,
                    goal, note)
    print(f'  {figure.line()}', flush=True)
    path = os.environ.get(FIGURES_ENV)
    if path:
        with open(path, 'a') as stream:
            stream.write(json.dumps(asdict(figure)) + '\n')
    return figure


def median_p99(values) -> tuple:
    """(median, 99th percentile) of a non-empty sequence (nearest-rank percentile)."""
    ordered = sorted(values)
    if not ordered:
        raise ValueError('no values to summarise')
    return statistics.median(ordered), ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]
