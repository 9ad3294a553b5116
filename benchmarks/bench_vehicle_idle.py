"""
CPU of the ``vehicle`` graph at rest: what the buoy's own computer spends doing nothing.

The installed ``vehicle`` graph (five drivers, safety, mission, frames, recorder; wall-clock
time, no plant) runs against the five devices emulated in a separate process (``device_emulators``,
whose ptys stand in for /dev/buoy/*, through the graph's BUOY_<DEVICE>_PORT variables). No
mission runs. Once every driver reports OK and after a settling time, the CPU each node uses
over WINDOW wall seconds is read from /proc. The emulators' own CPU is not counted: on the
vehicle they are the real devices.

Reference, same run: the same graph on rclpy's SingleThreadedExecutor (``BUOY_EXECUTOR=single``).
"""
import os
import pathlib
import subprocess
import sys

from buoy_bringup.graph import resolve_graph_path
from graph_run import bench_session, breakdown, measure_cores, run_graph, spin_until
from report import LOWER, report

DEVICES = ('depth', 'imu', 'hull', 'wing', 'ballast')
WINDOW = 30.0           # wall s measured per trial
SETTLE = 5.0            # wall s after every driver is OK
READY_TIMEOUT = 90.0    # wall s for the emulators and the graph to come up
GOAL = 0.15             # cores


def trial(executor, watcher, root: pathlib.Path, name: str, environment: dict) -> dict:
    """Run emulators and graph; return {node: cores} over the window, or {'error': why}."""
    directory = root / name
    devices = directory / 'devices'
    devices.mkdir(parents=True)
    env = dict(os.environ, BUOY_BAG=str(directory / 'bag'), **environment,
               **{f'BUOY_{device.upper()}_PORT': str(devices / device) for device in DEVICES})
    watcher.reset()
    with open(directory / 'emulators.log', 'w') as log:
        emulators = subprocess.Popen(
            [sys.executable, '-m', 'buoy_bringup.executables', 'buoy_sim', 'device_emulators',
             '--ros-args', '-p', f'device_dir:={devices}'],
            env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        if not spin_until(executor, lambda: all((devices / d).exists() for d in DEVICES),
                          READY_TIMEOUT):
            return {'error': f'the emulators made no ptys within {READY_TIMEOUT:g} s'}
        graph = resolve_graph_path('vehicle')
        with run_graph(graph, env, directory / 'graph.log') as launcher:
            if not spin_until(executor, watcher.drivers_ok, READY_TIMEOUT):
                return {'error': f'the drivers were not OK within {READY_TIMEOUT:g} s '
                                 f'(levels {watcher.levels})'}
            spin_until(executor, lambda: False, SETTLE)
            return measure_cores(executor, launcher, WINDOW)
    finally:
        emulators.terminate()
        emulators.wait(timeout=30)


def main() -> int:
    """Measure the graph at rest on the stack's executor, then on the fallback."""
    with bench_session('bench_vehicle_idle') as (executor, watcher, root):
        events = trial(executor, watcher, root, 'events', {})
        single = trial(executor, watcher, root, 'single', {'BUOY_EXECUTOR': 'single'})
    for name, result in (('events', events), ('single', single)):
        if 'error' in result:
            print(f'vehicle_idle ({name}): {result["error"]}', file=sys.stderr)
            return 1
    report('vehicle_idle', 'cores used by the vehicle graph at rest (no mission, wall clock)',
           sum(events.values()), 'cores',
           'the same graph on the SingleThreadedExecutor (BUOY_EXECUTOR=single)',
           sum(single.values()), LOWER, goal=f'<= {GOAL:g} cores',
           note=f'{WINDOW:g} wall s, devices emulated in another process (not counted); '
                f'by node: {breakdown(events, 3)}; fallback: {breakdown(single, 3)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
