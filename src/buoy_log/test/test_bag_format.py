"""The bag format: definitions, hashes, metadata and a round trip through rosbags (independent)."""
from pathlib import Path

from buoy_log.interfaces import DefinitionStore, msg_dependencies, UnknownTypeError
from buoy_log.metadata import read_metadata_file
from buoy_log.reader import BagReader
from buoy_log.writer import BagExistsError, BagWriter, WriterOptions
import pytest
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
import yaml


def test_full_text_lists_dependencies_depth_first_in_sorted_order():
    text = DefinitionStore().full_text('sensor_msgs/msg/Imu')
    sections = [line[5:] for line in text.splitlines() if line.startswith('MSG: ')]
    assert sections == ['geometry_msgs/Quaternion', 'geometry_msgs/Vector3', 'std_msgs/Header',
                        'builtin_interfaces/Time']
    assert ('\n' + '=' * 80 + '\nMSG: geometry_msgs/Quaternion\n') in text


def test_dependencies_ignore_comments_constants_and_primitives():
    text = '# Header header\nuint8 A = 1\nfloat64[9] c\nOther[] list\nstd_msgs/Header h\n'
    assert msg_dependencies(text, 'pkg') == ['pkg/Other', 'std_msgs/Header']


@pytest.mark.parametrize('type_name', ['buoy_msgs/msg/PlantState', 'buoy_msgs/msg/MissionState',
                                       'sensor_msgs/msg/Imu', 'std_msgs/msg/String'])
def test_schema_text_reproduces_the_installed_type_hash(type_name):
    """Check: rosbags parses our schema text, computes RIHS01 itself, and it equals rosidl's."""
    definition = DefinitionStore().definition(type_name)
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(definition.text, type_name))
    assert definition.type_hash.startswith('RIHS01_')
    assert store.hash_rihs01(type_name) == definition.type_hash


def test_unknown_type_names_the_type():
    with pytest.raises(UnknownTypeError, match='no_such_pkg'):
        DefinitionStore().definition('no_such_pkg/msg/Thing')
    with pytest.raises(UnknownTypeError, match='not of the form'):
        DefinitionStore().definition('not a type')


def test_round_trip_byte_for_byte_through_rosbags(mission_bag):
    path, written = mission_bag
    seen = []
    with AnyReader([path]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == {
            t: sum(1 for w in written if w[0] == t) for t in {w[0] for w in written}}
        for connection, timestamp, raw in reader.messages():
            seen.append((connection.topic, bytes(raw), timestamp))
            if connection.msgtype == 'buoy_msgs/msg/PlantState':
                ours = deserialize_message(bytes(raw), __import__('buoy_msgs.msg').msg.PlantState)
                theirs = reader.deserialize(raw, connection.msgtype)
                assert (theirs.x, theirs.z, theirs.header.frame_id) == (ours.x, ours.z, 'tank')
    assert seen == written
    ours = [(m.topic, m.data, m.log_time) for m in BagReader(path).messages()]
    assert ours == written


def test_metadata_yaml_is_rosbag2_version_9(mission_bag):
    path, written = mission_bag
    metadata = read_metadata_file(path)
    assert metadata.version == 9 and metadata.message_count == len(written)
    raw = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert raw['storage_identifier'] == 'mcap'
    assert raw['relative_file_paths'] == ['mission_0.mcap']
    qos = raw['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles'][0]
    assert qos['reliability'] == 'reliable'
    assert qos['deadline'] == {'sec': 9223372036, 'nsec': 854775807}


def test_mcap_records_carry_what_rosbag2_writes(mission_bag):
    from mcap.reader import make_reader
    path, _ = mission_bag
    with open(path / 'mission_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert reader.get_header().profile == 'ros2'
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        for channel in summary.channels.values():
            assert channel.message_encoding == 'cdr'
            assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
            assert (
                yaml.safe_load(channel.metadata['offered_qos_profiles'])[0]['history']
                == 'keep_last'
            )
        assert summary.statistics.message_count > 0
        records = list(reader.iter_metadata())
    assert [r.name for r in records] == ['rosbag2', 'rosbag2']
    final = yaml.safe_load(records[-1].metadata['serialized_metadata'])
    assert final['version'] == 9 and final['message_count'] == summary.statistics.message_count


def test_split_by_size_and_duration(tmp_path, mission_messages, write_bag):
    messages = mission_messages(600)
    by_size = write_bag(tmp_path / 'size', messages,
                        WriterOptions(max_file_size=20_000, chunk_size=8_000, fsync=False))
    files = sorted(p.name for p in (tmp_path / 'size').glob('*.mcap'))
    assert len(files) > 2
    by_time = write_bag(tmp_path / 'time', messages,
                        WriterOptions(max_file_duration=10_000_000_000, fsync=False))
    assert len(list((tmp_path / 'time').glob('*.mcap'))) == 3   # 30 s of data, 10 s per file
    for name, written in (('size', by_size), ('time', by_time)):
        with AnyReader([tmp_path / name]) as reader:
            assert [(c.topic, bytes(r), t) for c, t, r in reader.messages()] == written


def test_never_overwrites_a_bag(mission_bag):
    path, _ = mission_bag
    before = sorted(Path(path).iterdir())
    with pytest.raises(BagExistsError, match='refusing to overwrite'):
        BagWriter(path)
    assert sorted(Path(path).iterdir()) == before
