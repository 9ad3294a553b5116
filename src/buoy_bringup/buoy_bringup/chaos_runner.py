"""
``./buoy chaos [--runs N] [--seed S]``: the demo mission with one node SIGKILLed, many times.

Run ``i`` has the seed ``S + i``; the seed alone chooses the node and the moment
(:mod:`buoy_bringup.chaos`). Each run starts a sim graph of its own (plant at ``--speed``,
every node respawning as the graph file says), waits until every driver and both control
nodes report OK, sends the mission (the demo's, ``tank_demo.yaml``, unless ``--mission``),
SIGKILLs the chosen node's process (its PID from the launcher's log) at the chosen moment of
simulation time, then waits for the mission to complete, or for the supervisor to latch and
the buoy (plant truth) to surface, lets the recorder catch up with the mission's events,
stops the graph and reads the bag back. ``--lock FILE`` holds an exclusive ``flock`` on FILE
around each run (not the batch), so that runs take turns with other graph work on a shared
machine.

Output in ``--out`` (default ``runs/chaos-<date>-<time>``): ``seed-S/`` per run (``bag/``,
``graph.yaml``, ``graph.log``) and ``results.json`` (``speed``, ``mission``, ``counts``: runs,
complete, latched_surfaced, failed; per run: seed, node, at, killed, phase and depth at the
kill, outcome, cause, surface_after, what the bag holds, wall_time, passed, failures).
Prints the table and the counts. Exit status 0 if every run passed, 1 if one failed or the
run stopped early, 2 on bad input.
"""
import argparse
import contextlib
import datetime
import fcntl
import json
import os
import pathlib
import signal
import sys
import time

from ament_index_python.packages import get_package_share_directory
from buoy_bringup.chaos import (ChaosRun, COMPLETE, counts, format_table, judge_run, LATCHED,
                                plan_run)
from buoy_bringup.demo import DEFAULT_MISSION, DEFAULT_SPEED
from buoy_bringup.scenario import read_outcomes
from buoy_bringup.scenario_runner import Runner, start_graph, stop_graph, Stopped
from buoy_control.mission import load_mission_file, MissionError
from buoy_control.phases import Phase, phase_name
from buoy_control.plan import make_plan, Physics
from buoy_log.reader import BagError
from buoy_msgs.msg import MissionEvent
from buoy_msgs.srv import StartMission
from buoy_runtime import node as runtime
from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.parameter import Parameter

OVERTIME_FACTOR = 2.0           # a run gives up at this multiple of the plan's duration
SURFACE_DEPTH = 0.4             # m: the buoy at the surface after a latch
SURFACE_WITHIN = 300.0          # simulation s from the latch for the buoy to surface
RECORDER_DRAIN_TIMEOUT = 60.0   # wall s for the recorder to write the mission's events


class ChaosRunner(Runner):
    """The scenario runner's waits and calls, plus the mission's events and the recorder's."""

    def __init__(self, node, stop, speed):
        super().__init__(node, stop, speed)
        self.events_seen, self.recorded_events = 0, 0
        node.create_subscription(MissionEvent, 'mission/events', self._on_event, 50)
        node.create_subscription(DiagnosticArray, 'recorder/counts', self._on_counts, 10)

    def attach(self, graph, log_path):
        """Follow a new graph: forget the last one's events too."""
        super().attach(graph, log_path)
        self.events_seen = self.recorded_events = 0

    def _on_event(self, _message):
        self.events_seen += 1

    def _on_counts(self, message):
        for status in message.status:
            if status.name == '/mission/events':
                self.recorded_events = int(next(
                    (v.value for v in status.values if v.key == 'written'), 0))

    def ended(self):
        """Whether the mission completed or the supervisor latched."""
        return self.latched() or (self.state is not None and self.state.phase == Phase.COMPLETE)

    def fly(self, run, mission_file, duration):
        """Start the mission, make the kill, wait for the end; fill the ChaosRun ``run``."""
        reply = self.call(StartMission, 'mission/start',
                          StartMission.Request(mission_file=str(mission_file)))
        if not reply.success:
            run.notes.append(f'mission refused: {reply.message}')
            return
        start = self.sim_time()
        plan = run.plan
        self.tell(plan, f'mission {reply.mission_name} started; SIGKILL {plan.node} at '
                  f'{plan.at:g} s')
        self.wait(lambda: self.ended() or self.sim_time() - start >= plan.at,
                  sim_timeout=plan.at + 10.0)
        if self.ended():
            run.notes.append(f'the mission ended at {self.sim_time() - start:.1f} s, before '
                             'the kill')
        else:
            os.kill(self.pid_of(plan.node), signal.SIGKILL)
            run.killed = True
            run.phase, run.depth = phase_name(self.state.phase), self.depth()
            self.tell(plan, f'SIGKILL {plan.node} in {run.phase} at {run.depth:.2f} m')
        self.wait(self.ended, sim_timeout=OVERTIME_FACTOR * duration - (self.sim_time() - start))
        if self.latched():
            run.outcome, run.cause = LATCHED, self.safety.cause
            latched_at = self.sim_time()
            self.tell(plan, f'latched {run.cause}: {self.safety.reason}')
            if self.wait(lambda: self.depth() is not None and self.depth() < SURFACE_DEPTH,
                         sim_timeout=SURFACE_WITHIN):
                run.surface_after = self.sim_time() - latched_at
                self.tell(plan, f'surfaced after {run.surface_after:.1f} s')
        elif self.ended():
            run.outcome = COMPLETE
            self.tell(plan, f'mission complete at {self.sim_time() - start:.1f} s')
        if not self.wait(lambda: self.recorded_events >= self.events_seen,
                         wall_timeout=RECORDER_DRAIN_TIMEOUT):
            run.notes.append(f'the recorder wrote {self.recorded_events} of the '
                             f'{self.events_seen} mission events seen')

    def tell(self, plan, text):
        """Print a line about the run of ``plan`` with the simulation time."""
        print(f'[chaos] t={self.sim_time():8.1f} s  seed {plan.seed}: {text}', flush=True)


def read_bag(run, bag):
    """Give the ChaosRun what its bag holds."""
    try:
        outcomes = read_outcomes(bag)
    except BagError as error:
        run.bag_error = str(error)
        return
    run.bag_error = ''
    run.bag_mission_events = outcomes.mission_events
    run.bag_aborts = [cause for _, cause in outcomes.aborts]
    run.bag_completed = bool(outcomes.completions)


@contextlib.contextmanager
def held(lock_path):
    """Hold an exclusive flock on ``lock_path`` (None: no lock) while the block runs."""
    if lock_path is None:
        yield
        return
    with open(lock_path, 'a') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def one_run(runner, plan, directory, args, mission_file, duration):
    """Fly one ChaosRun on a graph of its own; Stopped propagates after the graph stopped."""
    run = ChaosRun(plan)
    wall = time.monotonic()
    with held(args.lock):
        graph, log_path = start_graph(directory, args.speed)
        runner.attach(graph, log_path)
        try:
            runner.ready()
            runner.fly(run, mission_file, duration)
        finally:
            stop_graph(graph)
            runner.forget_graph()
            read_bag(run, directory / 'bag')
            run.wall_time = time.monotonic() - wall
    return run


def entry(run):
    """One run's entry of results.json."""
    def rounded(value):
        return None if value is None else round(value, 2)

    failures = judge_run(run)
    return {'seed': run.plan.seed, 'node': run.plan.node, 'at': run.plan.at,
            'killed': run.killed, 'phase': run.phase, 'depth': rounded(run.depth),
            'outcome': run.outcome, 'cause': run.cause,
            'surface_after': rounded(run.surface_after), 'bag_error': run.bag_error,
            'bag_mission_events': run.bag_mission_events, 'bag_aborts': run.bag_aborts,
            'bag_completed': run.bag_completed, 'wall_time': rounded(run.wall_time),
            'passed': not failures, 'failures': failures, 'notes': run.notes}


def run_all(node, stop, args, mission_file, duration, out):
    """Fly every seed's run, write results.json after each, print the table; exit status."""
    runner = ChaosRunner(node, stop, args.speed)
    runs, error = [], None

    def write():
        report = {'speed': args.speed, 'mission': str(mission_file),
                  'first_seed': args.seed, 'counts': counts(runs), 'error': error,
                  'runs': [entry(run) for run in runs]}
        (out / 'results.json').write_text(json.dumps(report, indent=2) + '\n')

    for seed in range(args.seed, args.seed + args.runs):
        plan = plan_run(seed, duration)
        print(f'[chaos] run {seed - args.seed + 1} of {args.runs}: seed {seed}, SIGKILL '
              f'{plan.node} at {plan.at:g} s', flush=True)
        try:
            runs.append(one_run(runner, plan, out / f'seed-{seed}', args, mission_file,
                                duration))
        except Stopped as stopped:
            error = f'seed {seed}: {stopped}'
            break
        finally:
            write()
    print('\n' + format_table(runs), flush=True)
    print(f'[chaos] results in {out / "results.json"}', flush=True)
    if error:
        print(f'[chaos] stopped early: {error}', file=sys.stderr, flush=True)
    return 0 if not error and all(not judge_run(run) for run in runs) else 1


def parse_args(argv):
    """Parse the command line of ``./buoy chaos``."""
    parser = argparse.ArgumentParser(prog='./buoy chaos',
                                     description=__doc__.split('\n\n')[0].split(': ', 1)[1])
    parser.add_argument('--runs', type=int, default=10, help='how many runs (default 10)')
    parser.add_argument('--seed', type=int, default=1,
                        help="the first run's seed; run i has seed S + i (default 1)")
    parser.add_argument('--speed', type=float, default=DEFAULT_SPEED,
                        help='simulation seconds per wall second (default %(default)g)')
    parser.add_argument('--mission', metavar='FILE',
                        help=f"mission file (default: buoy_control's {DEFAULT_MISSION})")
    parser.add_argument('--out', help='output directory (default runs/chaos-<date>-<time>)')
    parser.add_argument('--lock', metavar='FILE',
                        help='hold an exclusive flock on FILE around each run')
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f'--runs must be at least 1, got {args.runs}')
    if not 0.1 <= args.speed <= 100.0:
        parser.error(f'--speed must be 0.1..100, got {args.speed:g}')
    return args


def main(argv=None):
    """Fly the chaos runs; print the table and counts; exit 1 if one failed."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    mission_file = pathlib.Path(args.mission or pathlib.Path(
        get_package_share_directory('buoy_control')) / 'missions' / DEFAULT_MISSION).resolve()
    try:
        duration = make_plan(load_mission_file(str(mission_file), Physics()), Physics()).duration
    except MissionError as error:
        print(f'chaos: {error}', file=sys.stderr)
        return 2
    out = pathlib.Path(args.out or pathlib.Path(os.environ.get('BUOY_REPO', '.')) / 'runs' / (
        'chaos-' + datetime.datetime.now().strftime('%Y%m%d-%H%M%S'))).resolve()
    if out.exists():
        print(f'chaos: {out} exists: choose another --out', file=sys.stderr)
        return 2
    out.mkdir(parents=True)
    print(f'[chaos] {args.runs} runs of {mission_file.name} (about {duration:.0f} s of '
          f'simulation time each) at {args.speed:g}x; output in {out}', flush=True)
    return runtime.run_node(
        lambda: rclpy.create_node('chaos', parameter_overrides=[
            Parameter('use_sim_time', value=True)]),
        'chaos', work=lambda node, stop: run_all(node, stop, args, mission_file, duration, out))


if __name__ == '__main__':
    sys.exit(main())
