"""The corruption corpus, recovery and the `bag` CLI: clear errors, every readable message out."""
import csv
import shutil

from buoy_log.bag_cli import main as bag
from buoy_log.reader import BagReader
from buoy_log.recover import recover_bag
from buoy_log.writer import WriterOptions
import pytest
from rosbags.highlevel import AnyReader
import yaml

SMALL_CHUNKS = WriterOptions(chunk_size=4096, fsync=False)


@pytest.fixture
def chunked_bag(tmp_path, mission_messages, write_bag):
    """Return a bag with many small chunks, so that damage hits one chunk among many."""
    path = tmp_path / 'chunked'
    return path, write_bag(path, mission_messages(), SMALL_CHUNKS)


def _read(path):
    reader = BagReader(path)
    return [(m.topic, m.data, m.log_time) for m in reader.messages()], reader.problems


def _is_ordered_subset(part, whole):
    position = 0
    for item in part:
        while position < len(whole) and whole[position] != item:
            position += 1
        if position == len(whole):
            return False
        position += 1
    return True


def _one_line_errors(capsys, *names):
    err = capsys.readouterr().err.strip().splitlines()
    assert err, 'expected an error on stderr'
    assert all(line.startswith('bag: ') for line in err), err
    assert any(all(name in line for name in names) for line in err), err
    return err


def _file(path):
    return path / f'{path.name}_0.mcap'


@pytest.mark.parametrize('keep', [0.3, 0.6, 0.97])
def test_truncated_file_gives_every_whole_chunk(chunked_bag, keep, capsys):
    path, written = chunked_bag
    data = _file(path).read_bytes()
    _file(path).write_bytes(data[:int(len(data) * keep)])
    messages, problems = _read(path)
    assert problems and 'truncated' in ' '.join(problems) or 'no footer' in ' '.join(problems)
    assert len(messages) > 0.8 * keep * len(written) - 60 and messages == written[:len(messages)]
    assert bag(['info', str(path)]) == 1
    out = capsys.readouterr()
    assert f'Messages:          {len(messages)}' in out.out
    assert str(_file(path)) in out.err


def test_corrupt_chunk_in_the_middle_is_skipped_and_the_rest_read(chunked_bag, capsys):
    path, written = chunked_bag
    data = bytearray(_file(path).read_bytes())
    middle = len(data) // 2
    data[middle:middle + 64] = b'\xff' * 64
    _file(path).write_bytes(bytes(data))
    messages, problems = _read(path)
    assert any('bytes skipped' in p or 'CRC' in p for p in problems), problems
    assert 0.8 * len(written) < len(messages) < len(written)
    assert _is_ordered_subset(messages, written)
    assert messages[-1] == written[-1]          # the reader resynchronised after the damage


def test_missing_metadata_yaml_reads_the_files_and_says_so(chunked_bag, capsys):
    path, written = chunked_bag
    (path / 'metadata.yaml').unlink()
    messages, problems = _read(path)
    assert messages == written
    assert bag(['info', str(path)]) == 1
    _one_line_errors(capsys, 'metadata.yaml', 'no such file')
    assert bag(['recover', str(path)]) == 0
    with AnyReader([path]) as reader:
        assert sum(1 for _ in reader.messages()) == len(written)


@pytest.mark.parametrize('content, expected', [(b'', 'not an MCAP file'),
                                               (b'hello world, not a bag', 'not an MCAP file')])
def test_garbage_files_are_named(tmp_path, content, expected, capsys):
    bad = tmp_path / 'garbage.mcap'
    bad.write_bytes(content)
    assert bag(['info', str(bad)]) == 1
    _one_line_errors(capsys, str(bad), expected)


def test_missing_bag_and_usage_errors(tmp_path, capsys):
    assert bag(['info', str(tmp_path / 'nothing')]) == 1
    _one_line_errors(capsys, 'nothing', 'no such bag')
    with pytest.raises(SystemExit) as usage:
        bag(['export', str(tmp_path)])          # --csv is required
    assert usage.value.code == 2


def test_unknown_message_type_is_reported_and_other_topics_exported(mission_bag, tmp_path, capsys):
    path, written = mission_bag
    # A schema without definition text is what a recorder writes for a type it cannot find.
    from mcap.writer import Writer
    odd = tmp_path / 'odd.mcap'
    with open(odd, 'wb') as stream:
        writer = Writer(stream)
        writer.start(profile='ros2')
        schema = writer.register_schema('other_msgs/msg/Unknown', 'ros2msg', b'')
        channel = writer.register_channel('/odd', 'cdr', schema)
        writer.add_message(channel, 1, b'\x00\x01\x00\x00', 1)
        writer.finish()
    shutil.copy(odd, path / 'odd.mcap')
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())
    info = metadata['rosbag2_bagfile_information']
    info['relative_file_paths'].append('odd.mcap')
    info['files'].append({'path': 'odd.mcap', 'starting_time': {'nanoseconds_since_epoch': 1},
                          'duration': {'nanoseconds': 0}, 'message_count': 1})
    (path / 'metadata.yaml').write_text(yaml.safe_dump(metadata))
    out_dir = tmp_path / 'csv'
    assert bag(['export', str(path), '--csv', str(out_dir)]) == 1
    _one_line_errors(capsys, '/odd', 'other_msgs/msg/Unknown')
    with open(out_dir / 'plant.state.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == sum(1 for w in written if w[0] == '/plant/state')
    assert float(rows[10]['x']) == pytest.approx(0.1)
    assert rows[0]['header.frame_id'] == 'tank'


def test_recover_after_a_crash_rewrites_a_whole_bag(chunked_bag, capsys):
    path, written = chunked_bag
    data = _file(path).read_bytes()
    cut = int(len(data) * 0.7)
    _file(path).write_bytes(data[:cut])
    (path / 'metadata.yaml').unlink()
    salvaged, _ = _read(path)
    assert bag(['recover', str(path)]) == 0
    assert (path / (_file(path).name + '.damaged')).stat().st_size == cut
    with AnyReader([path]) as reader:        # an independent reader accepts the result
        recovered = [(c.topic, bytes(r), t) for c, t, r in reader.messages()]
    assert recovered == salvaged == written[:len(salvaged)]
    report = recover_bag(path)
    assert not report.changed                # a whole bag is left alone
    assert bag(['info', str(path)]) == 0


def test_info_export_and_plot_of_a_mission(mission_bag, tmp_path, capsys):
    path, written = mission_bag
    assert bag(['info', str(path)]) == 0
    out = capsys.readouterr().out
    assert 'Topic: /plant/state   | Type: buoy_msgs/msg/PlantState | Count: 400' in out
    assert 'Duration:          19.950000000s' in out
    assert bag(['export', str(path), '--csv', str(tmp_path / 'csv')]) == 0
    with open(tmp_path / 'csv' / 'imu.data.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 80 and float(rows[1]['linear_acceleration.z']) == pytest.approx(9.815)
    assert rows[0]['orientation_covariance'] == '[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]'
    assert bag(['plot', str(path), '--out', str(tmp_path / 'plots')]) == 0
    names = sorted(p.name for p in (tmp_path / 'plots').glob('*.png'))
    assert names == ['depth.png', 'pitch.png', 'trajectory_xz.png', 'velocity.png',
                     'wing_buoyancy.png']
    assert all((tmp_path / 'plots' / n).stat().st_size > 10_000 for n in names)


def test_plot_skips_figures_without_data(tmp_path, mission_messages, write_bag, capsys):
    only_chat = [m for m in mission_messages(50) if m[1] in ('/chatter', '/imu/data')]
    write_bag(tmp_path / 'chat', only_chat)
    assert bag(['plot', str(tmp_path / 'chat'), '--out', str(tmp_path / 'plots')]) == 0
    out = capsys.readouterr().out
    assert [p.name for p in (tmp_path / 'plots').glob('*.png')] == ['pitch.png']
    assert 'note: depth: skipped' in out and 'note: velocity: skipped' in out
