"""
Campaign throughput: runs per second on two worker processes beside one, and the same table.

A campaign of ``RUNS`` glide legs (``glide_leg.yaml`` over four wing angles, two seeds each)
is flown by ``buoy_campaign.runner.fly_runs`` in one worker process, then in two; the figure
is the 2-worker rate beside the 1-worker rate of the same run (the ratio is the scaling: 2 is
linear on two cores). The check: both give the same results table, row for row.
"""
import os
import sys
import tempfile
import time

from buoy_campaign.campaign_file import load_campaign
from buoy_campaign.runner import fly_runs
from report import HIGHER, report

CAMPAIGN = """name: bench-scaling
seed: 4
runs: 2
missions: [glide_leg.yaml]
vary:
  mission.segments[0].glide.wing_angle: {grid: [20, 30, 40, 50]}
"""
RUNS = 8


def rate(runs, workers):
    """Return (runs per wall second, rows) of flying ``runs`` on ``workers`` processes."""
    start = time.perf_counter()
    outcomes = fly_runs(runs, workers=workers)
    return len(runs) / (time.perf_counter() - start), [o.row for o in outcomes]


def main():
    with tempfile.TemporaryDirectory() as directory:
        campaign = load_campaign(CAMPAIGN, os.path.join(directory, 'bench.yaml'))
    runs = campaign.expand()
    assert len(runs) == RUNS
    one, rows_one = rate(runs, 1)
    two, rows_two = rate(runs, 2)
    same = repr(rows_one) == repr(rows_two)
    report('campaign', f'campaign runs/s on 2 workers ({RUNS} glide legs)', two, 'runs/s',
           '1 worker, same runs', one, HIGHER, goal='near-linear: ratio near 2 on two cores',
           note=f'outcomes {sorted({r["outcome"] for r in rows_one})}; identical tables: '
           f'{same}; {os.cpu_count()} cores')
    if not same:
        print('the 1- and 2-worker tables differ', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
