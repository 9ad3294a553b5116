"""
``replay`` refuses what it cannot replay with a message naming what is wrong (exit status 2).

Each bag here is written with the project's MCAP writer; none of these needs a node: replay
reads the bag before it starts anything.
"""
from buoy_bringup import replay
from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.writer import BagWriter
from buoy_msgs.msg import Depth, MissionEvent, MissionState
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import String

START = 1_000_000_000_000   # ns
TYPES = {Depth: 'buoy_msgs/msg/Depth', MissionEvent: 'buoy_msgs/msg/MissionEvent',
         String: 'std_msgs/msg/String'}


def write_bag(directory, messages):
    """Write ``messages`` ((topic, message), ...) 0.1 s apart into a new bag; returns its path."""
    store = DefinitionStore()
    writer = BagWriter(directory)
    for topic, message in dict(messages).items():
        type_name = TYPES[type(message)]
        writer.add_topic(TopicInfo(topic, type_name, []), store.definition(type_name))
    for index, (topic, message) in enumerate(messages):
        writer.write(topic, serialize_message(message), START + index * 100_000_000)
    writer.close()
    return directory


def mission_bag(directory, plan=True, start=True):
    """Write a small bag of the mission graph's topics."""
    messages = [('/depth', Depth(depth=0.3)), ('/safety/events', MissionEvent(
        kind=MissionEvent.KIND_SAFETY_TRIGGER, cause='stale'))]
    if plan:
        messages.append(('/mission/plan', String(data='name: tiny\n')))
    kind = MissionEvent.KIND_MISSION_STARTED if start else MissionEvent.KIND_PHASE_CHANGED
    messages.append(('/mission/events', MissionEvent(
        kind=kind, from_phase=MissionState.PHASE_IDLE, to_phase=MissionState.PHASE_SELF_TEST)))
    messages += [('/depth', Depth(depth=0.3 + 0.01 * i)) for i in range(20)]
    return write_bag(directory, messages)


def refusal(capsys, path):
    """Run replay on ``path``; return its stderr after checking the exit status is 2."""
    assert replay.main([str(path)]) == replay.EXIT_UNUSABLE
    return capsys.readouterr().err


def test_a_missing_path_or_an_empty_directory_is_no_bag(tmp_path, capsys):
    assert 'no such bag' in refusal(capsys, tmp_path / 'nothing')
    (tmp_path / 'empty').mkdir()
    assert 'no .mcap file in the bag' in refusal(capsys, tmp_path / 'empty')


def test_a_file_that_is_not_mcap_is_named(tmp_path, capsys):
    text = tmp_path / 'notes.mcap'
    text.write_text('tank trial, 16 December\n' * 10)
    message = refusal(capsys, text)
    assert f'{text}: not a bag' in message
    assert 'not an MCAP file (bad magic at byte 0)' in message


def test_a_truncated_bag_is_named_with_the_way_to_recover_it(tmp_path, capsys):
    bag = mission_bag(tmp_path / 'bag')
    (mcap,) = bag.glob('*.mcap')
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])
    message = refusal(capsys, bag)
    assert f'{bag}: not a whole bag' in message
    assert 'truncated' in message or 'no footer' in message
    assert f'./buoy recover {bag}' in message


def test_a_bag_without_mission_topics_is_named(tmp_path, capsys):
    bag = write_bag(tmp_path / 'bag', [('/depth', Depth(depth=1.0 + 0.1 * i)) for i in range(5)])
    message = refusal(capsys, bag)
    assert f'{bag}: no mission/events topic (buoy_msgs/msg/MissionEvent)' in message
    assert 'topics: /depth' in message


def test_a_bag_without_a_mission_start_or_its_text_is_named(tmp_path, capsys):
    message = refusal(capsys, mission_bag(tmp_path / 'idle', start=False))
    assert '/mission/events holds no mission start: nothing to replay' in message
    message = refusal(capsys, mission_bag(tmp_path / 'unsaid', plan=False))
    assert '1 mission starts but 0 mission texts (mission/plan)' in message


@pytest.mark.parametrize('argument', ['--rate=0', '--clock=0', '--tolerance=-1'])
def test_bad_options_are_usage_errors(argument, tmp_path):
    with pytest.raises(SystemExit) as stop:
        replay.main([str(tmp_path), argument])
    assert stop.value.code == 2
