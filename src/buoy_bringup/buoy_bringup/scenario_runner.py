"""
``./buoy scenarios [NAME...]``: fault scenarios flown in sequence on the sim graph.

The runner starts the ``sim`` graph (plant at ``--speed``, the five drivers, safety,
mission, recorder) once, waits until every driver and both control nodes report OK, then
for each scenario (:mod:`buoy_bringup.scenario`, the files of ``share/buoy_bringup/
scenarios``): sends its mission, waits for the strike conditions, injects the fault through
the plant's ``inject_fault`` or SIGKILLs the node's process (its PID from the launcher's
log), waits for the expected outcome (the safety supervisor latched and the buoy, plant
truth, at the surface; the mission complete; or, with no supervisor left, the buoy at the
surface), notes the actuator drivers' dead-man trips (/diagnostics), then clears the fault
and resets safety (retrying until the cause has cleared), the mission (or waits for the
respawned mission node) and the plant. Every wait is in simulation time, with a wall-clock
backstop. Once all have run it stops the graph, reads the one bag of the run (each scenario
owns the simulation-time range from its start to the next one's), judges every scenario and
prints the pass/fail table. A scenario with ``graph_overrides`` (e.g. the safety node not
respawned) flies afterwards on a graph of its own, started for it and stopped after it (no
clean-up), with its own bag.

Output in ``--out`` (default ``runs/scenarios-<date>-<time>``): ``bag/``, ``graph.yaml``,
``graph.log`` (every node's output) of the shared graph, the same in ``NAME/`` for each
scenario on a graph of its own, and ``results.json`` (per scenario: name, fault, expected
outcome and cause, seen cause, ``latch_after``, ``surface_after``, ``completed_after`` and
``deadman_after`` in s of simulation time, ``time_range``, its ``bag``, what the bag shows
in that range (abort causes, completion, dead-man trips), ``passed``, ``failures``; plus
``speed``, ``wall_time``, ``graph_status``, ``error``). Exit status 0 if every scenario
passed, 1 if one failed, 2 on bad input.
"""
import argparse
import datetime
import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import time

from ament_index_python.packages import get_package_share_directory
from buoy_bringup.demo import graph_at_speed
from buoy_bringup.graph import load_graph
from buoy_bringup.launcher import die_with_parent
from buoy_bringup.scenario import (ACTUATOR_DRIVERS, format_table, judge, load_scenarios,
                                   Observation, read_outcomes)
from buoy_control.phases import Phase, phase_name
from buoy_control.plan import Physics
from buoy_log.reader import BagError
from buoy_msgs.msg import MissionState, PlantState, SafetyStatus
from buoy_msgs.srv import AbortMission, InjectFault, StartMission
from buoy_runtime import node as runtime
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.parameter import Parameter
from rclpy.time import Time
from std_srvs.srv import Trigger

DEFAULT_SPEED = 8.0           # simulation s per wall s: all scenarios pass at 8x on 2 loaded cores
READY_NODES = ('depth_driver', 'imu_driver', 'hull_driver', 'wing_driver', 'ballast_driver',
               'mission', 'safety')
READY_TIMEOUT = 180.0         # wall s for the graph's nodes to report OK
SERVICE_TIMEOUT = 60.0        # wall s for a service to appear and answer
RESET_TIMEOUT = 180.0         # wall s for safety/reset to be accepted (the cause clearing)
RESET_PERIOD = 1.0            # wall s between safety/reset attempts
WALL_FACTOR = 3.0             # a wait of T simulation s gives up after 3 T / speed + margin
WALL_MARGIN = 60.0            # wall s
STOP_TIMEOUT = 60.0           # wall s for the graph to stop after SIGINT
QUIET_TIME = 0.5              # wall s with no /diagnostics: a stopped graph's last ones are in
CLOCK_AGREEMENT = 5.0         # simulation s: this node's clock follows the running graph's
NOT_KILLABLE = ('plant',)     # required: killing it stops the graph


class Stopped(Exception):
    """The run cannot go on: a stop was requested or the graph exited."""


class Runner:
    """The runner's ROS side: what it hears of the graph, its service calls, its waits."""

    def __init__(self, node, stop, speed):
        self.node, self.stop, self.speed = node, stop, speed
        self.diagnostics_heard = time.monotonic()
        self.attach(None, None)
        node.create_subscription(MissionState, 'mission/state', self._set('state'), 10)
        node.create_subscription(SafetyStatus, 'safety/status', self._set('safety'), 10)
        node.create_subscription(PlantState, 'plant/state', self._set('plant'), 10)
        node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)
        self.clients = {}

    def attach(self, graph, log_path):
        """Follow a newly started graph (its launcher's Popen and log): forget the last one."""
        self.graph, self.log_path = graph, log_path
        self.state = self.safety = self.plant = None
        self.levels = {}
        self.deadman_trips = {}     # actuator driver: its last reported deadman_trips
        self.trip_times = []        # simulation s of every rise of one of those counts

    def _set(self, name):
        return lambda message: setattr(self, name, message)

    def _on_diagnostics(self, message):
        self.diagnostics_heard = time.monotonic()
        for status in message.status:
            name = status.name.split(':')[0]
            self.levels[name] = status.level
            trips = next((v.value for v in status.values if v.key == 'deadman_trips'), '')
            if name in ACTUATOR_DRIVERS and trips.isdigit():
                if int(trips) > self.deadman_trips.get(name, 0):
                    self.trip_times.append(self.sim_time())
                self.deadman_trips[name] = int(trips)

    def forget_graph(self):
        """
        After a graph has stopped: take what it sent last, then forget it.

        Its last /diagnostics can still wait in this node's queue; taken after the next
        graph is attached they would pass for that graph's (a dead-man count of the old
        graph hiding the new graph's trip, or its drivers' OK levels).
        """
        deadline = time.monotonic() + STOP_TIMEOUT
        while (time.monotonic() - self.diagnostics_heard <= QUIET_TIME
               and time.monotonic() < deadline and not self.stop):
            rclpy.spin_once(self.node, timeout_sec=0.05)
        self.attach(None, None)

    def sim_time(self):
        """Return the plant's simulation time (s), which this node's clock follows."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def spin_once(self):
        """Spin the node once; raise Stopped on a stop request or if the sim graph exited."""
        if self.stop:
            raise Stopped('stop requested')
        if self.graph.poll() is not None:
            raise Stopped(f'the sim graph exited (status {self.graph.returncode}); see '
                          f'{self.log_path}')
        rclpy.spin_once(self.node, timeout_sec=0.05)

    def wait(self, condition, sim_timeout=None, wall_timeout=None):
        """Spin until ``condition()``; False after ``sim_timeout`` s of simulation time."""
        if wall_timeout is None:
            wall_timeout = WALL_FACTOR * sim_timeout / self.speed + WALL_MARGIN
        wall_deadline = time.monotonic() + wall_timeout
        sim_deadline = None if sim_timeout is None else self.sim_time() + sim_timeout
        while not condition():
            if time.monotonic() > wall_deadline or (
                    sim_deadline is not None and self.sim_time() > sim_deadline):
                return False
            self.spin_once()
        return True

    def call(self, service_type, name, request):
        """Call a service and return its response; Stopped if it never answers."""
        client = self.clients.get(name) or self.node.create_client(service_type, name)
        self.clients[name] = client
        if not self.wait(client.service_is_ready, wall_timeout=SERVICE_TIMEOUT):
            raise Stopped(f'service {name} did not appear within {SERVICE_TIMEOUT:g} s')
        future = client.call_async(request)
        if not self.wait(future.done, wall_timeout=SERVICE_TIMEOUT):
            raise Stopped(f'service {name} did not answer within {SERVICE_TIMEOUT:g} s')
        return future.result()

    def ready(self):
        """
        Wait until the drivers and both control nodes report OK, and this clock is the graph's.

        The clock: this node's simulation time within CLOCK_AGREEMENT of the new plant's
        plant/state stamp. A second graph starts its /clock at 0; a node still at the last
        graph's time took the mission's start from it (./buoy chaos, seed 20 at 8x: a
        start at 614 s, so the kill at 341.7 s never fell due).
        """
        def ok():
            return (all(self.levels.get(name) == DiagnosticStatus.OK for name in READY_NODES)
                    and self.plant is not None and abs(self.sim_time() - Time.from_msg(
                        self.plant.header.stamp).nanoseconds * 1e-9) < CLOCK_AGREEMENT)
        if not self.wait(ok, wall_timeout=READY_TIMEOUT):
            raise Stopped(f'the graph did not come up within {READY_TIMEOUT:g} s: '
                          f'{self.levels} (see {self.log_path})')

    def latched(self):
        """Whether the safety supervisor reports its abort latched."""
        return self.safety is not None and self.safety.latched

    def depth(self):
        """Return the plant's true depth, m (positive down), or None before its first state."""
        return self.plant.z if self.plant is not None else None

    def pid_of(self, name):
        """Return the PID the launcher last started ``name`` with (its log)."""
        found = re.findall(rf'started {re.escape(name)} \(pid (\d+)\)', self.log_path.read_text())
        if not found:
            raise Stopped(f'no PID of {name} in {self.log_path}')
        return int(found[-1])

    def say(self, scenario, text):
        """Print a line about ``scenario`` with the simulation time."""
        print(f'[scenarios] t={self.sim_time():8.1f} s  {scenario.name}: {text}', flush=True)

    def run(self, scenario):
        """Fly one scenario; returns (Observation, simulation time it started at)."""
        seen = Observation()
        if not self.wait(lambda: not self.latched() and self.state is not None
                         and self.state.phase == Phase.IDLE, wall_timeout=SERVICE_TIMEOUT):
            seen.notes.append('the graph was not idle and unlatched before the start')
        start = self.sim_time()
        reply = self.call(StartMission, 'mission/start',
                          StartMission.Request(mission_yaml=scenario.mission_yaml))
        if not reply.success:
            seen.notes.append(f'mission refused: {reply.message}')
            return seen, start
        self.say(scenario, f'mission {reply.mission_name} started; strike when '
                 f'{scenario.strike.describe()}, then {scenario.fault.describe()}')
        strike = scenario.strike

        def strike_or_latch():
            return self.latched() or (self.state is not None and strike.holds(
                self.sim_time() - start, self.state.phase, self.depth()))
        if not self.wait(strike_or_latch, sim_timeout=strike.timeout):
            return seen, start
        if self.latched():
            seen.early_cause = self.safety.cause
            self.say(scenario, f'aborted before the fault: {self.safety.cause}: '
                     f'{self.safety.reason}')
            return seen, start
        self.strike(scenario)
        struck_at = self.sim_time()     # the fault holds once the service has answered
        seen.struck = True
        self.say(scenario, f'{scenario.fault.describe()} in {phase_name(self.state.phase)} '
                 f'at {self.depth():.2f} m')
        expect = scenario.expect
        if expect.cause:
            self.watch_latch(scenario, seen, struck_at)
        elif expect.complete:
            self.watch_completion(scenario, seen, struck_at)
        else:
            self.watch_surface(scenario, seen, struck_at)
        trips = [t - struck_at for t in self.trip_times if t >= struck_at]
        if trips:
            seen.deadman_after = trips[0]
            self.say(scenario, f"the drivers' dead-man tripped {seen.deadman_after:.1f} s "
                     'after the fault')
        return seen, start

    def watch_latch(self, scenario, seen, struck_at):
        """Wait for the latch, then for the buoy at the surface."""
        if not self.wait(self.latched, sim_timeout=scenario.expect.latch_within + 5.0):
            return
        latched_at = self.sim_time()
        seen.cause, seen.latch_after = self.safety.cause, latched_at - struck_at
        self.say(scenario, f'latched {seen.cause} after {seen.latch_after:.1f} s: '
                 f'{self.safety.reason}')
        self.watch_surface(scenario, seen, latched_at)

    def watch_surface(self, scenario, seen, since):
        """Wait for the buoy shallower than the surface depth; surface_after from ``since``."""
        expect = scenario.expect
        if self.wait(lambda: self.depth() is not None and self.depth() < expect.surface_depth,
                     sim_timeout=expect.surface_within + 10.0):
            seen.surface_after = self.sim_time() - since
            self.say(scenario, f'surfaced after {seen.surface_after:.1f} s')

    def watch_completion(self, scenario, seen, struck_at):
        """Wait for the mission to complete (or for a latch, which fails the scenario)."""
        def ended():
            return self.latched() or (self.state is not None
                                      and self.state.phase == Phase.COMPLETE)
        if not self.wait(ended, sim_timeout=scenario.expect.complete_within + 10.0):
            return
        if self.latched():
            seen.cause, seen.latch_after = self.safety.cause, self.sim_time() - struck_at
            self.say(scenario, f'latched {seen.cause}: {self.safety.reason}')
            return
        seen.completed_after = self.sim_time() - struck_at
        self.say(scenario, f'mission complete {seen.completed_after:.1f} s after the fault')

    def strike(self, scenario):
        """Inject the scenario's fault, or SIGKILL its node."""
        fault = scenario.fault
        if fault.kill:
            os.kill(self.pid_of(fault.kill), signal.SIGKILL)
            return
        reply = self.call(InjectFault, 'inject_fault', InjectFault.Request(
            device=fault.device, fault=fault.fault, duration=fault.duration, value=fault.value))
        if not reply.success:
            raise Stopped(f'{scenario.name}: inject_fault refused: {reply.message}')

    def clean_up(self, scenario, seen):
        """
        Clear the fault; reset safety, the mission and the plant for the next scenario.

        A mission still flying (the scenario failed before a latch) is aborted first, so that
        one failure does not leave the next scenario a busy mission node; a completed one is
        only reset.
        """
        fault = scenario.fault
        if fault.device:
            self.call(InjectFault, 'inject_fault',
                      InjectFault.Request(device=fault.device, fault='clear'))
        if not self.latched() and self.state is not None and self.state.phase not in (
                Phase.IDLE, Phase.COMPLETE):
            self.call(AbortMission, 'safety/abort',
                      AbortMission.Request(reason=f'scenario {scenario.name}: clean-up'))
            self.wait(self.latched, wall_timeout=SERVICE_TIMEOUT)
        deadline = time.monotonic() + RESET_TIMEOUT
        while True:
            reply = self.call(Trigger, 'safety/reset', Trigger.Request())
            if reply.success or reply.message == 'not latched':
                # The mission's own abort (or, for a respawned mission node, the supervisor's
                # latch it took at start), still on its way, may latch safety again
                # (mission_abort) and the mission refuses: then both are reset once more.
                reply = self.call(Trigger, 'mission/reset', Trigger.Request())
                if reply.success:
                    break
                seen.notes.append(f'mission/reset: {reply.message}')
            if time.monotonic() > deadline:
                raise Stopped(f'{scenario.name}: safety and mission not reset within '
                              f'{RESET_TIMEOUT:g} s: {reply.message}')
            self.wait(lambda: False, wall_timeout=RESET_PERIOD)
        self.call(Trigger, 'reset', Trigger.Request())


def fly(runner, scenario, clean_up=True):
    """Run one scenario and (unless told not to) clean up after it; (Observation, start s)."""
    wall = time.monotonic()
    seen, start = runner.run(scenario)
    if clean_up:
        runner.clean_up(scenario, seen)
    seen.wall_time = time.monotonic() - wall
    return seen, start


def time_ranges(starts, end):
    """
    [(start, stop)] of simulation time: each scenario's until the next one starts.

    The first scenario's range starts at 0: what its graph logged while starting is its own
    (a graph of its own is one scenario's whole span).
    """
    return list(zip([0.0] + starts[1:], starts[1:] + [end]))


def check_bag(bag, observations, ranges):
    """Give every Observation what the bag shows in its time range."""
    try:
        outcomes = read_outcomes(bag)
    except BagError as error:
        for seen in observations:
            seen.bag_error = str(error)
        return
    for seen, (start, stop) in zip(observations, ranges):
        seen.bag_causes = [cause for t, cause in outcomes.aborts if start <= t < stop]
        seen.bag_completed = any(start <= t < stop for t in outcomes.completions)
        seen.bag_deadman = sorted({driver for t, driver in outcomes.deadman_trips
                                   if start <= t < stop})


def graph_groups(scenarios, out):
    """
    [(directory, respawn overrides, scenarios)]: the graphs to start, in order.

    Every scenario without ``graph_overrides`` flies on one shared graph (in ``out``); each
    one with overrides gets a graph of its own (in ``out/NAME``), stopped after it.
    """
    shared = [s for s in scenarios if not s.own_graph]
    return ([(out, (), shared)] if shared else []) + [
        (out / s.name, s.respawn, [s]) for s in scenarios if s.own_graph]


def start_graph(directory, speed, respawn=()):
    """Start the sim graph at ``speed``; its graph.yaml, log, bag and devices in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    log_path = directory / 'graph.log'
    env = dict(os.environ, BUOY_DEVICE_DIR=str(directory / 'devices'),
               BUOY_BAG=str(directory / 'bag'))
    with open(log_path, 'wb') as log:
        graph = subprocess.Popen(
            [sys.executable, '-m', 'buoy_bringup.launcher',
             str(graph_at_speed(directory, speed, respawn=respawn))],
            stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
            preexec_fn=die_with_parent)    # no graph outlives a killed runner
    return graph, log_path


def stop_graph(graph):
    """Stop a graph (SIGINT, SIGKILL after STOP_TIMEOUT); return its exit status."""
    graph.send_signal(signal.SIGINT)
    try:
        return graph.wait(timeout=STOP_TIMEOUT)
    except subprocess.TimeoutExpired:
        graph.kill()
        return graph.wait()


def fly_on_graph(runner, directory, respawn, scenarios, speed):
    """
    Start a graph, fly ``scenarios`` on it, stop it and read its bag.

    Returns (observations, time ranges, the graph's exit status, the error that stopped the
    run or None). A graph of its own (``respawn`` given) is not cleaned up after its one
    scenario: it stops.
    """
    wall = time.monotonic()
    graph, log_path = start_graph(directory, speed, respawn)
    runner.attach(graph, log_path)
    flown, starts, error = [], [], None
    try:
        runner.ready()
        print(f'[scenarios] graph up in {directory} after {time.monotonic() - wall:.0f} s'
              + (f' (respawn: {dict(respawn)})' if respawn else ''), flush=True)
        for scenario in scenarios:
            seen, start = fly(runner, scenario, clean_up=not respawn)
            flown.append(seen)
            starts.append(start)
        end = runner.sim_time() + 1.0
    except Stopped as stopped:
        error, end = str(stopped), float('inf')
    finally:
        status = stop_graph(graph)
        runner.forget_graph()
    ranges = time_ranges(starts, end)
    check_bag(directory / 'bag', flown, ranges)
    return flown, ranges, status, error


def parse_args(argv):
    """Parse the command line of ``./buoy scenarios``."""
    parser = argparse.ArgumentParser(prog='./buoy scenarios',
                                     description=__doc__.split('\n\n')[0].split(': ', 1)[1])
    parser.add_argument('names', nargs='*', metavar='NAME', help='scenarios to run (all)')
    parser.add_argument('--speed', type=float, default=DEFAULT_SPEED,
                        help='simulation seconds per wall second (default %(default)g)')
    parser.add_argument('--out', help='output directory (default runs/scenarios-<date>-<time>)')
    parser.add_argument('--dir', help="scenario files' directory (default: the shipped ones)")
    args = parser.parse_args(argv)
    if not 0.1 <= args.speed <= 100.0:
        parser.error(f'--speed must be 0.1..100, got {args.speed:g}')
    return args


def main(argv=None):
    """Run the scenarios on one sim graph; print the table; exit 1 if one failed."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    share = pathlib.Path(get_package_share_directory('buoy_bringup'))
    missions = pathlib.Path(get_package_share_directory('buoy_control')) / 'missions'
    killable = {spec.full_name for spec in load_graph('sim').nodes} - set(NOT_KILLABLE)
    try:
        scenarios = load_scenarios(args.dir or share / 'scenarios', args.names,
                                   mission_dirs=[missions], killable=killable,
                                   physics=Physics())
    except ValueError as error:
        print(f'scenarios: {error}', file=sys.stderr)
        return 2
    out = pathlib.Path(args.out or pathlib.Path(os.environ.get('BUOY_REPO', '.')) / 'runs' / (
        'scenarios-' + datetime.datetime.now().strftime('%Y%m%d-%H%M%S'))).resolve()
    if out.exists():
        print(f'scenarios: {out} exists: choose another --out', file=sys.stderr)
        return 2
    out.mkdir(parents=True)
    return runtime.run_node(
        lambda: rclpy.create_node('scenarios', parameter_overrides=[
            Parameter('use_sim_time', value=True)]),
        'scenarios', work=lambda node, stop: run_all(node, stop, scenarios, out, args.speed))


def run_all(node, stop, scenarios, out, speed):
    """Fly the scenarios on their graphs, judge them from the bags; the exit status."""
    groups = graph_groups(scenarios, out)
    print(f'[scenarios] {len(scenarios)} scenarios on {len(groups)} sim graph(s) at {speed:g}x: '
          f'{", ".join(s.name for s in scenarios)}; output in {out}', flush=True)
    runner = Runner(node, stop, speed)
    wall = time.monotonic()
    rows, entries, statuses, error = [], [], [], None
    for directory, respawn, group in groups:
        flown, ranges, status, error = fly_on_graph(runner, directory, respawn, group, speed)
        statuses.append(status)
        for scenario, seen, span in zip(group, flown, ranges):
            row = (scenario, seen, judge(scenario, seen))
            rows.append(row)
            entries.append(result_entry(*row, span, directory / 'bag'))
        if error:
            break
    wall_time = time.monotonic() - wall
    graph_status = next((status for status in statuses if status != 0), 0)
    report = {'speed': speed, 'wall_time': round(wall_time, 1), 'graph_status': graph_status,
              'error': error, 'scenarios': entries}
    (out / 'results.json').write_text(json.dumps(report, indent=2) + '\n')
    print('\n' + format_table(rows), flush=True)
    print(f'[scenarios] {wall_time:.0f} s of wall time; results in {out / "results.json"}',
          flush=True)
    if error:
        print(f'[scenarios] stopped early: {error}', file=sys.stderr, flush=True)
    complete = not error and len(rows) == len(scenarios)
    return 0 if complete and all(verdict.passed for _, _, verdict in rows) else 1


def result_entry(scenario, seen, verdict, span, bag):
    """One scenario's entry of results.json (``span``: its simulation-time range, s)."""
    def rounded(value):
        return None if value is None or value == float('inf') else round(value, 2)

    return {'name': scenario.name, 'description': scenario.description,
            'mission': scenario.mission_name, 'fault': scenario.fault.describe(),
            'strike': scenario.strike.describe(), 'expected': scenario.expect.describe(),
            'expected_cause': scenario.expect.cause, 'respawn': dict(scenario.respawn),
            'seen_cause': seen.cause, 'early_cause': seen.early_cause,
            'latch_after': rounded(seen.latch_after),
            'surface_after': rounded(seen.surface_after),
            'completed_after': rounded(seen.completed_after),
            'deadman_after': rounded(seen.deadman_after),
            'time_range': [rounded(span[0]), rounded(span[1])], 'bag': str(bag),
            'bag_causes': seen.bag_causes, 'bag_completed': seen.bag_completed,
            'bag_deadman': seen.bag_deadman, 'bag_error': seen.bag_error,
            'wall_time': rounded(seen.wall_time), 'passed': verdict.passed,
            'failures': list(verdict.failures), 'notes': seen.notes}


if __name__ == '__main__':
    sys.exit(main())
