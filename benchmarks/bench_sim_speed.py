"""
Highest speed factor at which the whole ``sim`` graph keeps up on this machine.

The installed ``sim`` graph (plant, the five drivers on the emulated ports, the mission and
safety nodes once the graph has them, the recorder) is started at each speed factor of
FACTORS in turn, with the plant's ``speed`` parameter. After every driver reports OK, a
window of WINDOW wall seconds is measured; a factor keeps up if, over that window,

- the plant gave up no step (``missed_steps`` of its /diagnostics status did not grow), and
- every topic of the bag holds, per second of simulation time, at least RATE_SHARE of the
  messages it holds at speed 1 in the same run, less one for the window's edges: a message
  lost anywhere between a device and the bag (a driver or the recorder falling behind) shows
  as a deficit. /diagnostics is not compared: the plant reports its health every wall second
  by design, so that topic's rate per simulation second falls as the speed rises.

The search stops at the first factor that does not keep up. Reported beside the goal (10x).

Second figure: the cores the graph's nodes used at 1x on the stack's executor (the
EventsExecutor, ``BUOY_EXECUTOR`` unset) beside the same graph at 1x on rclpy's
SingleThreadedExecutor (``BUOY_EXECUTOR=single``), in the same run.
"""
import os
import pathlib
import sys

from buoy_bringup.graph import resolve_graph_path
from buoy_log.reader import BagReader
from graph_run import bench_session, breakdown, measure_cores, run_graph, spin_until
from report import HIGHER, LOWER, report
import yaml

FACTORS = (1.0, 2.0, 5.0, 10.0, 12.0, 15.0, 20.0, 30.0, 50.0, 100.0)
GOAL = 10.0
WINDOW = 8.0            # wall s measured per factor
READY_TIMEOUT = 90.0    # wall s for the graph to come up
RATE_SHARE = 0.97       # of a topic's speed-1 rate that counts as keeping up
MIN_RATE = 1.0          # Hz of simulation time: slower topics are not compared
WALL_RATE_TOPICS = ('/diagnostics',)


def graph_at(speed: float, directory: pathlib.Path) -> pathlib.Path:
    """Write the installed sim graph with the plant at ``speed`` into ``directory``."""
    document = yaml.safe_load(resolve_graph_path('sim').read_text())
    plant = next(node for node in document['nodes'] if node['name'] == 'plant')
    plant['parameters'].append({'speed': float(speed)})
    path = directory / 'graph.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def trial(speed: float, executor, watcher, root: pathlib.Path, name: str = None,
          environment: dict = None) -> dict:
    """Run the graph at ``speed``: {'missed': steps given up, 'rates': {topic: Hz}} or error."""
    directory = root / (name or f'speed_{speed:g}')
    directory.mkdir()
    env = dict(os.environ, BUOY_DEVICE_DIR=str(directory / 'devices'),
               BUOY_BAG=str(directory / 'bag'), **(environment or {}))
    (directory / 'devices').mkdir()
    watcher.reset()
    with run_graph(graph_at(speed, directory), env, directory / 'graph.log') as launcher:
        if not spin_until(executor, lambda: watcher.plant and watcher.drivers_ok(),
                          READY_TIMEOUT):
            return {'error': f'the graph did not come up within {READY_TIMEOUT:g} s '
                             f'(levels {watcher.levels})'}
        spin_until(executor, lambda: False, 2.0)         # settle after start-up
        start_time, start_missed = watcher.plant_counters()
        by_node = measure_cores(executor, launcher, WINDOW)
        end_time, end_missed = watcher.plant_counters()
    counts = {}
    for message in BagReader(directory / 'bag').messages(
            start=int(start_time * 1e9), end=int(end_time * 1e9)):
        counts[message.topic] = counts.get(message.topic, 0) + 1
    span = end_time - start_time
    return {'missed': end_missed - start_missed, 'span': span, 'cores': sum(by_node.values()),
            'by_node': by_node,
            'rates': {topic: count / span for topic, count in counts.items()}}


def shortfalls(result: dict, reference: dict) -> list:
    """
    Topics whose simulation-time rate fell below RATE_SHARE of the speed-1 rate.

    One message is allowed for the window's edges; WALL_RATE_TOPICS are not compared.
    """
    edge = 1.0 / result['span']             # one message over the window, in Hz
    return [f'{topic} {result["rates"].get(topic, 0.0):.1f} Hz of {rate:.1f}'
            for topic, rate in sorted(reference['rates'].items())
            if rate >= MIN_RATE and topic not in WALL_RATE_TOPICS
            and result['rates'].get(topic, 0.0) < RATE_SHARE * rate - edge]


def search(executor, watcher, root: pathlib.Path) -> tuple:
    """Raise the speed factor until the graph falls behind: (best, why it stopped, results)."""
    best, reference, load = 0.0, None, {}
    for speed in FACTORS:
        result = trial(speed, executor, watcher, root)
        if 'error' in result:
            return best, f'{speed:g}x: {result["error"]}', load
        reference = reference or result
        load[speed] = result
        short = shortfalls(result, reference)
        print(f'  {speed:g}x: {result["span"]:.1f} s of simulation time, '
              f'the nodes used {result["cores"]:.2f} of {os.cpu_count()} cores '
              f'({breakdown(result["by_node"])}), '
              f'{result["missed"]} steps given up, '
              f'{"topics short: " + ", ".join(short) if short else "every topic at rate"}',
              flush=True)
        if result['missed'] or short:
            return best, (f'{speed:g}x fails: {result["missed"]} steps given up'
                          + (f'; short: {", ".join(short)}' if short else '')), load
        best = speed
    return best, 'every factor kept up', load


def main() -> int:
    """Find the highest speed factor; then the cores at 1x on the fallback executor."""
    with bench_session('bench_sim_speed') as (executor, watcher, root):
        best, reason, load = search(executor, watcher, root)
        fallback = trial(1.0, executor, watcher, root, 'single_executor',
                         {'BUOY_EXECUTOR': 'single'})
    if 1.0 not in load:
        print(f'sim_speed: {reason}', file=sys.stderr)
        return 1
    results_1x = load[1.0]
    report('sim_speed', 'whole sim graph keeps up (no step given up, every topic at rate)',
           best, 'x', 'goal', GOAL, HIGHER, goal=f'>= {GOAL:g}x',
           note=f'factors tried {", ".join(f"{f:g}" for f in FACTORS)}; {WINDOW:g} wall s each; '
                f'{reason}; cores used by the nodes: '
                + ', '.join(f'{r["cores"]:.2f} at {speed:g}x' for speed, r in load.items()))
    if 'error' in fallback:
        print(f'sim_speed: single executor at 1x: {fallback["error"]}', file=sys.stderr)
        return 1
    report('sim_speed', 'cores used by the whole sim graph at 1x (EventsExecutor)',
           results_1x['cores'],
           'cores', 'the same graph on the SingleThreadedExecutor (BUOY_EXECUTOR=single)',
           fallback['cores'], LOWER,
           note=f'{WINDOW:g} wall s; by node: {breakdown(results_1x["by_node"])}; fallback: '
                f'{breakdown(fallback["by_node"])}, {fallback["missed"]} steps given up')
    return 0


if __name__ == '__main__':
    sys.exit(main())
