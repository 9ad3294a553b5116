#!/usr/bin/env python3
"""
Benchmark of the campaign engine: one run of the tank demo mission, as a real-time factor.

The engine's factor (simulated seconds per wall second of ``buoy_campaign.engine.fly``, best
of a few runs) is reported beside the Plant alone stepped through the same simulated time
at the same step in the same run: ``Plant.step`` once per step (what the plant node does),
and the engine's own compiled stepping (``Plant.step_through`` over the same batches). The
goal is 1000x real time per core.
"""
import os
import sys
import time

from report import HIGHER, report

REPEATS = 3              # each figure is the best of this many runs (a shared machine)


def demo_mission():
    """Path of the shipped tank demo mission."""
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('buoy_control'), 'missions',
                        'tank_demo.yaml')


def engine_factor(path):
    """(real-time factor, simulated s, plant step s) of the best of REPEATS engine runs."""
    from buoy_campaign.engine import fly, Run, RunSpec
    fly(RunSpec(path, time_limit=5.0))      # compile, plan and cache
    best, simulated = 0.0, 0.0
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = fly(RunSpec(path))
        wall = time.perf_counter() - start
        simulated = result.measures['duration']
        best = max(best, simulated / wall)
    return best, simulated, Run(RunSpec(path)).dt


def plant_factor(simulated, dt, batch):
    """Real-time factor of the Plant alone over ``simulated`` s: step() or step_through()."""
    import numpy as np
    from buoy_model import Plant
    best = 0.0
    steps = int(round(simulated / dt))
    for _ in range(REPEATS):
        plant = Plant()
        plant.command_ballast(1e-4)
        if batch:
            wings, volumes = np.zeros(batch), np.full(batch, 1e-4)
            plant.step_through(dt, wings, volumes)
            start = time.perf_counter()
            for _ in range(steps // batch):
                plant.step_through(dt, wings, volumes)
        else:
            plant.step(dt)
            start = time.perf_counter()
            for _ in range(steps):
                plant.step(dt)
        best = max(best, simulated / (time.perf_counter() - start))
    return best


def main():
    """Measure and report; returns the exit status."""
    path = demo_mission()
    factor, simulated, dt = engine_factor(path)
    note = f'tank_demo.yaml, {simulated:.0f} s simulated, plant dt {dt * 1e3:.0f} ms'
    report('campaign_engine', 'engine real-time factor, one run on one core', factor, 'x',
           'the Plant alone, Plant.step each step', plant_factor(simulated, dt, 0), HIGHER,
           goal='1000x', note=note)
    report('campaign_engine', 'engine real-time factor, one run on one core', factor, 'x',
           'the Plant alone, step_through in batches of 5 steps',
           plant_factor(simulated, dt, 5), HIGHER, goal='1000x', note=note)
    return 0


if __name__ == '__main__':
    sys.exit(main())
