#!/usr/bin/env python3
"""
Benchmark of the buoy dynamics: real-time stepping, batch integration, the plant loop.

Reports each figure beside a baseline measured in the same run: the same kernel run as
straightforward pure Python (``NUMBA_DISABLE_JIT=1``, in a child process). Fails if the
compiled kernel's trajectories differ from the baseline's.
"""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from report import HIGHER, LOWER, report

DT_REALTIME = 0.01       # s, the plant node's step
BATCH_CASES = 1000
BATCH_SECONDS = 100.0
BATCH_REPEATS = 3        # the batch is timed this many times; the best run counts
BATCH_DT = 0.1           # s, offline batch step (accuracy printed below)


def measure_stepping(n_steps):
    """Wall seconds per Plant.step(DT_REALTIME) during a dive with the wing moving."""
    from buoy_model import Plant
    plant = Plant(initial_state=[0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    plant.command_ballast(3e-4)
    plant.command_wing(math.radians(30))
    plant.step(DT_REALTIME)  # compile / warm up
    start = time.perf_counter()
    for _ in range(n_steps):
        plant.step(DT_REALTIME)
    return (time.perf_counter() - start) / n_steps, plant.state_vector.tolist()


def measure_loop(seconds, step_rate=200.0):
    """Run PlantLoop at speed 1 on the wall clock for ``seconds``: (real-time factor, status)."""
    from buoy_model import Plant
    from buoy_sim.plant_source import PlantLoop, PlantSource
    source = PlantSource(Plant())
    source.step_to(1.0 / step_rate, 0.0, 50e-6)      # compile / warm up
    loop = PlantLoop(source, lambda now: (0.0, 50e-6), step_rate=step_rate)
    started = time.monotonic()
    loop.start()
    time.sleep(seconds)
    loop.stop()
    wall = time.monotonic() - started
    if loop.error is not None:
        raise loop.error
    status = loop.status()
    return status.sim_time / wall, status


def batch_inputs(n_cases):
    """Return the first ``n_cases`` of a fixed set of dives (wing 10-90 deg, m0 0.1-0.5 kg)."""
    rng = np.random.default_rng(7)
    wing = np.radians(rng.uniform(10.0, 90.0, BATCH_CASES))[:n_cases]
    m0 = rng.uniform(0.1, 0.5, BATCH_CASES)[:n_cases]
    states = np.zeros((n_cases, 6))
    states[:, 1] = 1.0
    return states, wing, m0 / 1025.0


def measure_batch(n_cases, dt, seconds, repeats=1):
    """
    Return the wall seconds to integrate ``n_cases`` dives of ``seconds`` together.

    Best of ``repeats``: on a shared machine the fastest run is the least disturbed one.
    """
    from buoy_model import Dynamics
    dynamics = Dynamics().with_parameters(water_depth=1e6)
    n_steps = int(round(seconds / dt))
    dynamics.integrate_batch(*batch_inputs(1), dt, 1)  # warm up
    walls = []
    for _ in range(repeats):
        states, wing, volume = batch_inputs(n_cases)
        start = time.perf_counter()
        history = dynamics.integrate_batch(states, wing, volume, dt, n_steps,
                                           record_every=n_steps)
        walls.append(time.perf_counter() - start)
    return min(walls), history[:, -1].tolist()


def child(mode):
    """Run one measurement in this process and print it as JSON (used for the baseline)."""
    if mode == 'stepping':
        cost, final = measure_stepping(2000)
        print(json.dumps({'cost': cost, 'final': final}))
    else:
        wall, final = measure_batch(5, BATCH_DT, BATCH_SECONDS)
        print(json.dumps({'wall': wall, 'final': final}))


def baseline(mode):
    env = os.environ.copy()
    env['NUMBA_DISABLE_JIT'] = '1'
    out = subprocess.run([sys.executable, __file__, '--child', mode], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    """Report stepping cost and batch rate beside the pure-Python kernel; 1 if they disagree."""
    print('buoy dynamics (kernel compiled with numba; baseline: the same kernel with '
          'NUMBA_DISABLE_JIT=1)')
    cost, _ = measure_stepping(20000)
    base = baseline('stepping')
    report('dynamics', f'Plant.step at dt = {DT_REALTIME * 1e3:.0f} ms (RK4, actuators moving)',
           cost * 1e6, 'us/step', 'pure-Python kernel', base['cost'] * 1e6, LOWER,
           goal=f'<= {DT_REALTIME / 1000 * 1e6:.0f} us (1000x real time)')
    same_steps = np.allclose(measure_stepping(2000)[1], base['final'], rtol=1e-9, atol=1e-12)

    wall, finals = measure_batch(BATCH_CASES, BATCH_DT, BATCH_SECONDS, repeats=BATCH_REPEATS)
    base = baseline('batch')
    same_batch = np.allclose(finals[:5], base['final'], rtol=1e-9, atol=1e-12)
    report('dynamics', f'batch: {BATCH_CASES} dives of {BATCH_SECONDS:.0f} s, dt = {BATCH_DT} s',
           BATCH_CASES * BATCH_SECONDS / wall, 'simulated s per wall s',
           'pure-Python kernel (5 cases)', 5 * BATCH_SECONDS / base['wall'], HIGHER,
           goal='>= 100,000 simulated s per wall s',
           note=f'best of {BATCH_REPEATS}; max position error of dt = {BATCH_DT} s against '
                f'dt = 5 ms after {BATCH_SECONDS:.0f} s: {batch_error() * 1e6:.1f} um')
    factor, status = measure_loop(2.0)
    report('dynamics', "PlantLoop (the plant node's stepping thread) at 200 Hz, speed 1, 2 s",
           factor, 'x', 'requested speed', 1.0, HIGHER, goal='about 1.0, no step given up',
           note=f'{status.steps} steps, {status.missed_steps} given up, worst lag '
                f'{status.worst_lag * 1e3:.1f} ms')
    if not (same_steps and same_batch):
        print("the compiled kernel does not give the baseline's trajectory", file=sys.stderr)
        return 1
    return 0


def batch_error():
    """Max position error (m) of the batch step against dt = 5 ms after BATCH_SECONDS."""
    from buoy_model import Dynamics
    dynamics = Dynamics().with_parameters(water_depth=1e6)
    states, wing, volume = batch_inputs(20)
    coarse = dynamics.integrate_batch(states.copy(), wing, volume, BATCH_DT,
                                      int(BATCH_SECONDS / BATCH_DT), int(BATCH_SECONDS / BATCH_DT))
    fine = dynamics.integrate_batch(states.copy(), wing, volume, 0.005,
                                    int(BATCH_SECONDS / 0.005), int(BATCH_SECONDS / 0.005))
    return float(np.max(np.abs(coarse[:, -1, :2] - fine[:, -1, :2])))


if __name__ == '__main__':
    if len(sys.argv) == 3 and sys.argv[1] == '--child':
        child(sys.argv[2])
    else:
        sys.exit(main())
