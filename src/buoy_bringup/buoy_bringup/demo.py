"""
``./buoy demo``: the default mission flown by the whole simulated vehicle, then its summary.

The sim graph runs the simulated plant (the dynamics on simulation time, --speed times faster
than real time, feeding the emulated sensors and flying the emulated servo and pump), the five
drivers talking to those devices byte for byte as to the real ones, the mission node, the
safety supervisor and the recorder, every node on the plant's /clock. The demo sends the
mission (an Argo profile, a switch to Glider mode, three yos, a switch back and an Argo ascent
unless --mission names another), shows its progress until it completes or aborts, then
summarises the bag (phases, depth, distance, each glide leg's steady angle beside the
dynamics model flown through the same leg and its steady glide, aborts, driver faults, the
energy by buoy_model's power model) and plots it.

Everything goes into ``runs/<date>-<time>/`` (``runs/latest`` links to it): ``bag/``,
``plots/``, ``summary.json`` (the keys of :mod:`buoy_log.summary`, plus ``speed``,
``wall_time`` and, per yo, ``dive_steady_model_deg`` and ``climb_steady_model_deg``, the
model's steady glide of each leg's commands, beside the model flown through the leg) and
``graph.yaml``.
"""
import argparse
import datetime
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

from ament_index_python.packages import get_package_share_directory
from buoy_bringup.graph import resolve_graph_path
from buoy_bringup.replay import node_inputs
from buoy_control.mission import load_mission_file, MissionError
from buoy_control.plan import make_plan, Physics
from buoy_control.sensors import VELOCITY_WINDOW
from buoy_log.reader import BagReader
from buoy_log.summary import format_summary, summarize
from buoy_model import Dynamics, load_parameters, ParameterError
from buoy_model.energy import PowerModel
from buoy_msgs.msg import MissionEvent, MissionState
from buoy_msgs.srv import StartMission
from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.parameter import Parameter
import yaml

DEFAULT_MISSION = 'tank_demo.yaml'
DEFAULT_SPEED = 8.0            # simulation s per wall s (the sim graph keeps up at 10x on 2 cores)
PROGRESS_PERIOD = 2.0          # wall s between progress lines
START_TIMEOUT = 60.0           # wall s for the graph to come up and accept the mission
OVERTIME_FACTOR = 2.0          # the demo gives up at this multiple of the plan's duration
RECORD_MARGIN = 3.0            # simulation s recorded after the mission ends
RECORDER_DRAIN_TIMEOUT = 60.0  # wall s the demo waits for the recorder to catch up at the end
SURFACE_DEPTH = 0.3            # m: after an abort the demo waits for the buoy to come up to here
EMERGENCY_ASCENT_LIMIT = 300.0  # simulation s the demo waits for an aborted buoy to surface
FINAL_PHASES = (MissionState.PHASE_COMPLETE, MissionState.PHASE_ABORT)
PHASE_NAMES = {value: name.lower().replace('_', ' ') for name, value in vars(MissionState).items()
               if name.startswith('PHASE_')}


class DemoNode:
    """The demo's ROS side: the start client and the latest mission state."""

    def __init__(self):
        self.node = rclpy.create_node('demo', parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        self.start_client = self.node.create_client(StartMission, 'mission/start')
        self.state = None
        self.recorded = {}
        self.events_seen = 0
        self.node.create_subscription(MissionState, 'mission/state', self._on_state, 10)
        self.node.create_subscription(MissionEvent, 'mission/events', self._on_event, 50)
        self.node.create_subscription(DiagnosticArray, 'recorder/counts', self._on_counts, 10)

    def _on_state(self, message):
        self.state = message

    def _on_event(self, _message):
        self.events_seen += 1

    def _on_counts(self, message):
        self.recorded = {
            status.name: int(next(v.value for v in status.values if v.key == 'written'))
            for status in message.status}

    def recording_inputs(self):
        """Whether the bag holds every topic the mission and safety nodes take from the drivers."""
        inputs = node_inputs(self.node, ('mission', 'safety'))
        return bool(inputs) and all(self.recorded.get(topic, 0) > 0 for topic in inputs)

    def sim_time(self) -> float:
        """Return the plant's simulation time (s), which this node's clock follows."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def spin_once(self, graph):
        """Spin a little; SystemExit if the graph stopped."""
        if graph.poll() is not None:
            raise SystemExit(f'demo: the sim graph stopped early (status {graph.returncode})')
        rclpy.spin_once(self.node, timeout_sec=0.05)

    def start(self, mission_file, graph):
        """Send the mission once the mission node answers; SystemExit if it refuses it."""
        deadline = time.monotonic() + START_TIMEOUT
        while not self.start_client.service_is_ready():
            if time.monotonic() > deadline:
                raise SystemExit('demo: the mission node did not come up within '
                                 f'{START_TIMEOUT:g} s (see runs/ros_log)')
            self.spin_once(graph)
        # The bag must hold what the mission node knew at the start, for `./buoy replay`:
        # every sensor, and a velocity window of depth readings.
        while not self.recording_inputs():
            if time.monotonic() > deadline:
                raise SystemExit('demo: the recorder did not record the sensors within '
                                 f'{START_TIMEOUT:g} s (see runs/ros_log)')
            self.spin_once(graph)
        self.spin_until(graph, self.sim_time() + VELOCITY_WINDOW)
        future = self.start_client.call_async(StartMission.Request(mission_file=str(mission_file)))
        while not future.done():
            if time.monotonic() > deadline:
                raise SystemExit('demo: the mission node did not answer the start request')
            self.spin_once(graph)
        reply = future.result()
        if not reply.success:
            raise SystemExit(f'demo: the mission was refused: {reply.message}')
        print(f'[demo] mission {reply.mission_name} accepted: {reply.message}', flush=True)

    def fly(self, graph, sim_limit):
        """Print progress until the mission completes or aborts (or ``sim_limit`` s pass)."""
        started = self.sim_time()
        next_line = 0.0
        while self.state is None or self.state.phase not in FINAL_PHASES:
            self.spin_once(graph)
            if time.monotonic() >= next_line and self.state is not None:
                next_line = time.monotonic() + PROGRESS_PERIOD
                print(f'[demo] t={self.sim_time() - started:7.1f} s  '
                      f'{PHASE_NAMES.get(self.state.phase, self.state.phase):<16} '
                      f'depth {self.state.depth:5.2f} m  segment {self.state.segment_index + 1}/'
                      f'{self.state.segment_count}', flush=True)
            if self.sim_time() - started > sim_limit:
                print(f'[demo] the mission has not ended after {sim_limit:.0f} s of simulation '
                      'time: stopping', flush=True)
                return
        print(f'[demo] t={self.sim_time() - started:7.1f} s  mission '
              f'{PHASE_NAMES[self.state.phase]}'
              + (f': {self.state.abort_reason}' if self.state.abort_reason else ''), flush=True)
        if self.state.phase == MissionState.PHASE_ABORT:
            print('[demo] emergency ascent: waiting for the buoy to surface', flush=True)
            self.spin_until(graph, self.sim_time() + EMERGENCY_ASCENT_LIMIT,
                            lambda: self.state.depth < SURFACE_DEPTH)
            print(f'[demo] t={self.sim_time() - started:7.1f} s  depth {self.state.depth:.2f} m',
                  flush=True)
        self.spin_until(graph, self.sim_time() + RECORD_MARGIN)
        self.drain_recorder(graph)

    def drain_recorder(self, graph):
        """Wait until the bag holds every mission event this node saw (a loaded recorder lags)."""
        deadline = time.monotonic() + RECORDER_DRAIN_TIMEOUT
        while self.recorded.get('/mission/events', 0) < self.events_seen:
            if time.monotonic() > deadline:
                print(f"[demo] the recorder wrote {self.recorded.get('/mission/events', 0)} of "
                      f'the {self.events_seen} mission events within {RECORDER_DRAIN_TIMEOUT:g} '
                      's: stopping it anyway', flush=True)
                return
            self.spin_once(graph)

    def spin_until(self, graph, sim_time, condition=lambda: False):
        """Spin until ``condition()`` holds or the simulation clock reaches ``sim_time`` (s)."""
        while self.sim_time() < sim_time and not condition():
            self.spin_once(graph)


def graph_at_speed(out, speed, plant_params=None, model_params=None, respawn=()) -> pathlib.Path:
    """
    Write the sim graph with the plant at ``speed`` into the run's directory.

    ``plant_params``: a plant parameters file (buoy_model's model.yaml form, e.g. what
    ``./buoy identify --out`` writes) the simulated plant flies, after its defaults.
    ``model_params``: the same form, the dynamics the mission node plans with and whose
    neutral trim its depth holds start from (its ``plant_params`` parameter).
    ``respawn``: ((node name, respawns), ...) overriding the graph file's ``respawn``.
    """
    document = yaml.safe_load(resolve_graph_path('sim').read_text())
    nodes = {node['name']: node for node in document['nodes']}
    nodes['plant']['parameters'].append({'speed': float(speed)})
    if plant_params:
        nodes['plant']['parameters'].append(str(pathlib.Path(plant_params).resolve()))
    if model_params:
        nodes['mission']['parameters'].append(
            {'plant_params': str(pathlib.Path(model_params).resolve())})
    for name, respawns in respawn:
        nodes[name]['respawn'] = bool(respawns)
    path = out / 'graph.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def steady_model_angles(mission, physics) -> list:
    """Return (dive, climb) steady glide angles (deg) of the dynamics model for every yo."""
    angles = []
    for segment in mission.segments:
        if segment.kind != 'glide':
            continue
        values = segment.values
        dive = physics.dynamics.steady_glide(values.wing_angle, values.dive_buoyancy)
        climb = physics.dynamics.steady_glide(-values.wing_angle, -values.climb_buoyancy)
        pair = (round(math.degrees(abs(dive.glide_angle)), 2),
                round(math.degrees(abs(climb.glide_angle)), 2))
        angles += [pair] * int(values.yos)
    return angles


def run(what, package, executable, *args):
    """Run an installed executable as ``ros2 run`` would; stop the demo if it fails."""
    print(f'\n--- {what}: {executable} {" ".join(args)}', flush=True)
    command = [sys.executable, '-m', 'buoy_bringup.executables', package, executable, *args]
    result = subprocess.run(command, env=os.environ.copy())
    if result.returncode != 0:
        raise SystemExit(f'demo: {what} failed (exit {result.returncode})')


def run_directory(repo, requested) -> pathlib.Path:
    """Make the run's output directory; a default one (not ``--out``) becomes ``runs/latest``."""
    runs = repo / 'runs'
    out = pathlib.Path(requested or runs / datetime.datetime.now().strftime('%Y%m%d-%H%M%S'))
    out = out.resolve()
    if out.exists():
        raise SystemExit(f'demo: {out} exists: choose another --out')
    out.mkdir(parents=True)
    if requested:
        return out
    latest = runs / 'latest'
    if latest.is_symlink() or not latest.exists():
        latest.unlink(missing_ok=True)
        latest.symlink_to(out)
    return out


def parse_args(argv):
    """Parse the command line of ``./buoy demo``."""
    parser = argparse.ArgumentParser(prog='./buoy demo', description=__doc__.split('\n\n')[0])
    parser.add_argument('--mission', metavar='FILE',
                        help=f"mission file (default: buoy_control's {DEFAULT_MISSION})")
    parser.add_argument('--speed', type=float, default=DEFAULT_SPEED,
                        help='simulation seconds per wall second (default %(default)g)')
    parser.add_argument('--out', help='output directory (default runs/<date>-<time>, which '
                        'runs/latest then links to)')
    parser.add_argument('--plant-params', metavar='FILE', help='plant parameters file the '
                        'simulated plant flies (e.g. from ./buoy identify --out)')
    parser.add_argument('--model-params', metavar='FILE', help='plant parameters file the '
                        'mission plans with and starts its trim from')
    args = parser.parse_args(argv)
    if not 0.1 <= args.speed <= 100.0:
        parser.error(f'--speed must be 0.1..100, got {args.speed:g}')
    return args


def main(argv=None) -> int:
    """Fly the mission on the sim graph, then summarise and plot its bag."""
    args = parse_args(argv)
    mission_file = pathlib.Path(args.mission or pathlib.Path(
        get_package_share_directory('buoy_control')) / 'missions' / DEFAULT_MISSION).resolve()
    try:
        params = {path: load_parameters(path) for path in (args.plant_params, args.model_params)
                  if path}
    except ParameterError as error:
        raise SystemExit(f'demo: {error}')
    physics = Physics(Dynamics(params[args.model_params]) if args.model_params else None)
    try:
        mission = load_mission_file(str(mission_file), physics)
    except MissionError as error:
        raise SystemExit(f'demo: {error}')
    plan = make_plan(mission, physics)
    out = run_directory(pathlib.Path(os.environ['BUOY_REPO']), args.out)
    print(__doc__.split('\n\n')[1].replace('\n', ' '), '\n', flush=True)
    print(f'[demo] mission {mission.name} from {mission_file}: about {plan.duration:.0f} s of '
          f'simulation time, {plan.duration / args.speed:.0f} s of wall time at {args.speed:g}x',
          flush=True)
    os.environ.update(BUOY_DEVICE_DIR=str(out / 'devices'), BUOY_BAG=str(out / 'bag'))
    graph = subprocess.Popen([sys.executable, '-m', 'buoy_bringup.launcher',
                              str(graph_at_speed(out, args.speed, args.plant_params,
                                                 args.model_params))], env=os.environ.copy())
    wall_start = time.monotonic()
    rclpy.init()
    demo = DemoNode()
    try:
        demo.start(mission_file, graph)
        demo.fly(graph, OVERTIME_FACTOR * plan.duration)
    except (KeyboardInterrupt, ExternalShutdownException):
        print('[demo] interrupted: stopping the graph', flush=True)
    finally:
        demo.node.destroy_node()
        rclpy.try_shutdown()
        graph.send_signal(signal.SIGINT)
        graph_status = graph.wait()
    wall_time = time.monotonic() - wall_start
    if graph_status != 0:
        raise SystemExit(f'demo: the sim graph exited with status {graph_status}')

    reader = BagReader(out / 'bag')
    summary = summarize(reader, physics.dynamics.integrate_inputs, PowerModel.load())
    for yo, (dive, climb) in zip(summary['yos'], steady_model_angles(mission, physics)):
        yo.update(dive_steady_model_deg=dive, climb_steady_model_deg=climb)
    summary.update(speed=args.speed, wall_time=round(wall_time, 1))
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    run('what was recorded', 'buoy_log', 'bag', 'info', str(out / 'bag'))
    run('figures of the run', 'buoy_log', 'bag', 'plot', str(out / 'bag'),
        '--out', str(out / 'plots'))
    print(f'\n--- the mission, from its bag ({wall_time:.0f} s of wall time)\n')
    print(format_summary(summary))
    print(f'\ndemo: done. Everything is in {out}' + (':' if args.out else ' (runs/latest):'))
    for path in sorted(out.rglob('*')):
        if path.is_file() and 'devices' not in path.parts:
            print(f'  {path.relative_to(out)}')
    return 0 if summary['final_phase'] == 'complete' else 1


if __name__ == '__main__':
    sys.exit(main())
