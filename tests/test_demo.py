"""
``./buoy demo`` on the whole sim graph, run once for the module: its mission, its bag, its replay.

The demo runs at its default speed into a temporary directory while this module's node looks
at the live graph (which topics its nodes publish). Then: the mission completed with the
phases its plan lists, in order; the bag holds every topic of the graph; ``replay`` of the bag
reproduces its transitions, and a copy with one recorded transition taken out diverges there.
The bag also shows the closed loop: park held within its dead band, X advancing through
every yo (the wings flip only once the buoy turns), on the plant's truth. And the headless
campaign engine, flying the same mission from the same files, predicts the graph's phases.
"""
from dataclasses import dataclass
import json
import math
import pathlib
import re
import shutil
import sys
import time

from ament_index_python.packages import get_package_share_directory
from buoy_bringup.demo import DEFAULT_SPEED
from buoy_campaign.engine import fly, PHASE_NAMES, RunSpec
from buoy_control import replay as comparison
from buoy_control.mission import load_mission_file
from buoy_control.plan import make_plan, Physics
from buoy_log.decode import Decoders
from buoy_log.interfaces import MessageDefinition
from buoy_log.reader import BagReader
from buoy_log.writer import BagWriter
from buoy_msgs.msg import MissionEvent, MissionState
import pytest
import yaml

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1500)]
DEMO_TIMEOUT = 900.0      # wall s: about 2 minutes at the default speed on 2 loaded cores
REPLAY_TIMEOUT = 600.0    # wall s
LOOK_PERIOD = 1.0         # wall s between two looks at the live graph's topics
KEPT_AFTER_TAMPERING = 20.0   # s of bag kept after the transition taken out
# s: how far the engine's phase changes may be from the graph's, from the mission's start.
# A graph's transition lands on a 10 Hz depth sample seen through the serial latency and the
# /clock steps (40 ms at 8x), and its lateness carries into every later phase; the engine
# starts with no sensor heard yet (the graph's drivers stream before the start). The wall
# time's latencies count speed times over in simulation time, so the tolerance is a second
# per unit of the demo's speed. Measured over the demo's 23 transitions on a loaded machine:
# 1.8 s at most at 4x, 4.2 s at 8x (the 20th). A real divergence (a missed inflection, a
# phase timeout) is tens of seconds.
ENGINE_TOLERANCE = 1.0 * DEFAULT_SPEED


@dataclass
class DemoRun:
    """What the demo left: its directory, exit status, output, and the topics seen live."""

    out: pathlib.Path
    status: int
    output: str
    published: set        # topics that a node of the graph other than the recorder published


@pytest.fixture(scope='module')
def demo(tmp_path_factory, module_processes, module_ros_node, wait_until):
    """Run the demo once; return a DemoRun."""
    out = tmp_path_factory.mktemp('demo') / 'run'
    process = module_processes.start(
        [sys.executable, '-m', 'buoy_bringup.demo', '--out', str(out)], name='demo')
    own = module_ros_node.get_name()
    published, next_look = set(), [0.0]

    def look_and_check_finished():
        if time.monotonic() >= next_look[0]:
            next_look[0] = time.monotonic() + LOOK_PERIOD
            for name, _ in module_ros_node.get_topic_names_and_types():
                publishers = {info.node_name for info in
                              module_ros_node.get_publishers_info_by_topic(name)}
                if publishers - {own, 'recorder'}:
                    published.add(name)
        return process.poll() is not None

    finished = wait_until(look_and_check_finished, timeout=DEMO_TIMEOUT, spin=module_ros_node)
    assert finished, module_processes.output(process)[-3000:]
    return DemoRun(out, process.returncode, module_processes.output(process), published)


def replay(processes, wait_until, bag):
    """Run ``replay BAG`` to its end; return (exit status, output)."""
    process = processes.start([sys.executable, '-m', 'buoy_bringup.replay', str(bag)],
                              name='replay')
    assert wait_until(lambda: process.poll() is not None, timeout=REPLAY_TIMEOUT), (
        processes.output(process)[-3000:])
    return process.returncode, processes.output(process)


def test_the_demo_mission_completes_with_its_phases_in_order(demo):
    assert demo.status == 0, demo.output[-3000:]
    physics = Physics()
    mission = load_mission_file(str(pathlib.Path(get_package_share_directory('buoy_control'))
                                    / 'missions' / 'tank_demo.yaml'), physics)
    planned = [step.phase.name.lower().replace('_', ' ')
               for step in make_plan(mission, physics).steps]
    summary = json.loads((demo.out / 'summary.json').read_text())
    assert summary['mission'] == mission.name
    assert [phase['phase'] for phase in summary['phases']] == planned + ['complete']
    starts = [phase['start'] for phase in summary['phases']]
    assert starts == sorted(starts)
    assert summary['final_phase'] == 'complete'
    assert summary['aborts'] == []
    assert len(summary['yos']) == 3


def test_the_glide_angles_agree_with_the_model_flown_the_same_way(demo):
    """
    Each leg's steady-part angle against the dynamics model flown through the same leg.

    The plant is that model, so only the plant node's step, the emulated actuators' sampling
    and the 10 Hz truth separate them: 0.3 deg (buoy_log README, summary).
    """
    summary = json.loads((demo.out / 'summary.json').read_text())
    for yo in summary['yos']:
        for leg in ('dive', 'climb'):
            assert yo[f'{leg}_steady_s'] >= 10.0, yo
            assert abs(yo[f'{leg}_angle_deg'] - yo[f'{leg}_model_deg']) < 0.3, yo
            assert yo[f'{leg}_steady_model_deg'] > 0.0


def test_the_bag_holds_every_topic_of_the_graph(demo):
    config = yaml.safe_load((pathlib.Path(get_package_share_directory('buoy_bringup'))
                             / 'config' / 'sim.yaml').read_text())
    excluded = re.compile(config['recorder']['ros__parameters']['exclude'])
    expected = {name for name in demo.published if not excluded.search(name)}
    assert len(expected) < len(demo.published), 'the graph publishes /clock, not recorded'
    reader = BagReader(demo.out / 'bag')
    topics, counts, _ = reader.topics()
    assert reader.problems == []
    assert sorted(expected - set(topics)) == []
    state = next(name for name, info in topics.items()
                 if info.type == 'buoy_msgs/msg/MissionState')
    assert counts[state] > 0


def test_replay_of_the_demo_bag_reproduces_its_transitions(demo, processes, wait_until):
    status, output = replay(processes, wait_until, demo.out / 'bag')
    assert status == 0, output[-3000:]
    reader = BagReader(demo.out / 'bag')
    _, counts, _ = reader.topics()
    match = re.search(r'replay: OK: the same (\d+) mission and (\d+) safety transitions', output)
    assert match, output[-3000:]
    assert int(match.group(1)) == counts['/mission/events'] > 0
    assert int(match.group(2)) == counts['/safety/events']


def decoded(bag, topic):
    """Every message of ``topic`` in ``bag``, decoded, in log-time order."""
    reader = BagReader(bag)
    _, _, definitions = reader.topics()
    decoders = Decoders(definitions)
    return [decoders.decode(message.type, message.data) for message in reader.messages({topic})]


def test_park_holds_its_dead_band_and_x_advances_through_every_yo(demo):
    physics = Physics()
    mission = load_mission_file(str(pathlib.Path(get_package_share_directory('buoy_control'))
                                    / 'missions' / 'tank_demo.yaml'), physics)
    argo, glide = mission.segments[0].values, mission.segments[1].values
    states = decoded(demo.out / 'bag', '/mission/state')
    park = [m for m in states if m.phase == MissionState.PHASE_PARK]
    settled = [m.depth for m in park if m.phase_elapsed > argo.park_time / 2]
    assert settled and all(abs(depth - argo.park_depth) <= argo.park_dead_band
                           for depth in settled), [round(m.depth, 2) for m in park]
    plant = decoded(demo.out / 'bag', '/plant/state')
    gliding = [p for p in plant if abs(p.wing_angle) < math.radians(60)]
    backwards = max(a.x - b.x for a, b in zip(gliding, gliding[1:]))
    assert backwards < 0.02, f'flew {backwards:.3f} m backwards'
    band = glide.bottom - glide.top
    assert gliding[-1].x - gliding[0].x > glide.yos * band, 'X advances at least a band a yo'


def tampered_copy(bag, directory):
    """
    Copy ``bag`` into ``directory`` without its descent -> park event, and stop soon after.

    Returns the recorded event taken out (decoded).
    """
    reader = BagReader(bag)
    topics, _, definitions = reader.topics()
    decoders = Decoders(definitions)
    dropped = None
    for message in reader.messages({'/mission/events'}):
        event = decoders.decode(message.type, message.data)
        if (event.kind, event.from_phase, event.to_phase) == (
                MissionEvent.KIND_PHASE_CHANGED, MissionState.PHASE_DESCENT,
                MissionState.PHASE_PARK):
            dropped = (message.log_time, event)
            break
    assert dropped is not None, 'the demo bag has no descent -> park event'
    writer = BagWriter(directory)
    for name, info in topics.items():
        writer.add_topic(info, MessageDefinition(info.type, 'ros2msg', definitions[info.type],
                                                 info.type_description_hash))
    end = dropped[0] + int(KEPT_AFTER_TAMPERING * 1e9)
    for message in reader.messages(end=end):
        if message.topic == '/mission/events' and message.log_time == dropped[0]:
            continue
        writer.write(message.topic, message.data, message.log_time, message.publish_time)
    writer.close()
    return dropped[1]


def test_replay_of_a_tampered_bag_names_the_divergence(demo, tmp_path, processes, wait_until):
    dropped = tampered_copy(demo.out / 'bag', tmp_path / 'bag')
    shutil.copy(demo.out / 'graph.yaml', tmp_path / 'graph.yaml')
    status, output = replay(processes, wait_until, tmp_path / 'bag')
    assert status == 1, output[-3000:]
    report = output[output.index('replay: DIVERGED'):]
    assert 'extra transition' in report.splitlines()[0], report
    recorded, replayed = report.splitlines()[1:3]
    assert recorded == '  recorded: (none)'
    assert replayed.startswith('  replayed: t=') and 'descent -> park' in replayed, report
    offset = float(re.search(r't=([0-9.]+) s', replayed).group(1))
    start = min(scan.first_time for scan in BagReader(demo.out / 'bag').scans())
    dropped_at = (dropped.header.stamp.sec * 1e9 + dropped.header.stamp.nanosec - start) * 1e-9
    assert offset == pytest.approx(dropped_at, abs=2.0)


def phase_changes(events):
    """Return phase changes (time s from the start, from phase, to phase) as Transitions."""
    return [comparison.Transition(comparison.MISSION, time, 0, int(from_phase), int(to_phase),
                                  '', '')
            for time, from_phase, to_phase in events]


def test_the_engine_predicts_the_demo_phases_and_times(demo):
    recorded = decoded(demo.out / 'bag', '/mission/events')
    start = recorded[0].header.stamp.sec + recorded[0].header.stamp.nanosec * 1e-9
    graph = phase_changes(
        (event.header.stamp.sec + event.header.stamp.nanosec * 1e-9 - start,
         event.from_phase, event.to_phase) for event in recorded)
    mission = pathlib.Path(get_package_share_directory('buoy_control')) / 'missions' / \
        'tank_demo.yaml'
    run = fly(RunSpec(mission=str(mission), seed=0))
    engine = phase_changes((time, PHASE_NAMES[from_name], PHASE_NAMES[to_name])
                           for time, from_name, to_name, _ in run.events)
    result = comparison.compare(graph, engine, ENGINE_TOLERANCE)
    assert result.same, result.divergence.describe()
    assert run.outcome == 'complete' and result.matched[comparison.MISSION] == len(graph) > 20
    # the summary's energy, from the graph's actuator states, is what the engine integrated
    energy = json.loads((demo.out / 'summary.json').read_text())['energy']
    assert energy['cycles'] == run.measures['cycles'] > 0
    for key in ('energy_J', 'energy_per_cycle_J', 'energy_hotel_J'):
        assert energy[key] == pytest.approx(run.measures[key], rel=0.03), key
    assert energy['energy_pump_J'] == pytest.approx(run.measures['energy_pump_J'], rel=0.15)
