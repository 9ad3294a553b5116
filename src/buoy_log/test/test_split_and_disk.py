"""Split bags read as one, and a bag on a disk that fills up stays readable (BagWriter, no ROS)."""
import errno
import filecmp
import io
import json
import os

from buoy_log import writer as writer_module
from buoy_log.bag_cli import main as bag
from buoy_log.disk import delete_oldest_runs, free_bytes
from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import read_metadata_file, TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.reader import BagReader, scan_file
from buoy_log.writer import BagWriteError, BagWriter, RESERVE_FILE, WriterOptions
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from std_msgs.msg import String
import yaml

SECOND = 1_000_000_000


def _rosbags(path):
    """Return [(topic, bytes, log time)] as rosbags (the independent reader) reads the bag."""
    with AnyReader([path]) as reader:
        return [(c.topic, bytes(raw), t) for c, t, raw in reader.messages()]


def _ours(path):
    reader = BagReader(path)
    return [(m.topic, m.data, m.log_time) for m in reader.messages()], reader.problems


def _chatter_writer(path, options):
    writer = BagWriter(path, options)
    writer.add_topic(TopicInfo('/chatter', 'std_msgs/msg/String', [QosProfile()]),
                     DefinitionStore().definition('std_msgs/msg/String'))
    return writer


def _noise(i, size=3000):
    """Return a message that does not compress: its number, then random hex."""
    return serialize_message(String(data=f'{i} {os.urandom(size // 2).hex()}'))


def test_a_file_splits_after_its_duration_as_rosbag2_does(tmp_path):
    """rosbag2 splits before the first message *more* than max-bag-duration after the file's."""
    writer = _chatter_writer(tmp_path / 'bag', WriterOptions(max_file_duration=3 * SECOND,
                                                             fsync=False))
    for second in range(10):
        writer.write('/chatter', _noise(second, 10), second * SECOND)
    metadata = writer.close()
    assert [f['message_count'] for f in metadata['files']] == [4, 4, 2]


def test_a_size_split_leaves_no_empty_last_file(tmp_path):
    """The size is checked before a message, as rosbag2 does: no file ends up without one."""
    for count in range(1, 12):
        path = tmp_path / f'bag{count}'
        writer = _chatter_writer(path, WriterOptions(max_file_size=8000, chunk_size=1,
                                                     fsync=False))
        for i in range(count):
            writer.write('/chatter', _noise(i), i * SECOND)
        files = writer.close()['files']
        assert all(f['message_count'] for f in files), (count, files)
        assert sorted(p.name for p in path.glob('*.mcap')) == sorted(f['path'] for f in files)


def test_metadata_of_a_three_file_bag_lists_every_file(tmp_path, mission_messages, write_bag):
    path = tmp_path / 'split'
    written = write_bag(path, mission_messages(600),        # 30 s of data, 10 s per file
                        WriterOptions(max_file_duration=10 * SECOND, fsync=False))
    raw = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    names = ['split_0.mcap', 'split_1.mcap', 'split_2.mcap']
    assert raw['relative_file_paths'] == names
    assert [f['path'] for f in raw['files']] == names
    times = sorted(t for _, _, t in written)
    assert raw['starting_time']['nanoseconds_since_epoch'] == times[0]
    assert raw['duration']['nanoseconds'] == times[-1] - times[0]
    assert raw['message_count'] == len(written) == sum(f['message_count'] for f in raw['files'])
    for entry in raw['files']:
        scan = scan_file(path / entry['path'])
        assert scan.complete and not scan.problems
        assert entry['message_count'] == sum(scan.counts.values())
        assert entry['starting_time']['nanoseconds_since_epoch'] == scan.first_time
        assert entry['duration']['nanoseconds'] == scan.last_time - scan.first_time
    counts = {e['topic_metadata']['name']: e['message_count']
              for e in raw['topics_with_message_count']}
    assert counts == {t: sum(1 for w in written if w[0] == t) for t in counts}
    assert _rosbags(path) == written            # one bag, every message, in order
    assert _ours(path) == (written, [])


def test_the_bag_commands_read_a_split_bag_as_the_whole(tmp_path, mission_messages, write_bag,
                                                        capsys):
    messages = mission_messages(400)
    write_bag(tmp_path / 'whole', messages)
    write_bag(tmp_path / 'split', messages, WriterOptions(max_file_duration=7 * SECOND,
                                                          fsync=False))
    assert len(read_metadata_file(tmp_path / 'split').files) == 3
    outputs = {}
    for name in ('whole', 'split'):
        capsys.readouterr()
        assert bag(['info', str(tmp_path / name)]) == 0
        info = capsys.readouterr().out
        outputs[name] = [line for line in info.splitlines()
                         if line.lstrip().startswith(('Duration', 'Messages', 'Topic'))]
        assert bag(['export', str(tmp_path / name), '--csv', str(tmp_path / f'{name}.csv')]) == 0
        assert bag(['summary', str(tmp_path / name),
                    '--json', str(tmp_path / f'{name}.json')]) == 0
        assert bag(['plot', str(tmp_path / name), '--out', str(tmp_path / f'{name}.png')]) == 0
    assert outputs['whole'] and outputs['whole'] == outputs['split']
    csv_files = sorted(p.name for p in (tmp_path / 'whole.csv').iterdir())
    assert csv_files and filecmp.cmpfiles(tmp_path / 'whole.csv', tmp_path / 'split.csv',
                                          csv_files, shallow=False)[0] == csv_files
    assert json.loads((tmp_path / 'whole.json').read_text()) == \
        json.loads((tmp_path / 'split.json').read_text())
    assert sorted(p.name for p in (tmp_path / 'split.png').iterdir()) == \
        sorted(p.name for p in (tmp_path / 'whole.png').iterdir())


class FillingFile(io.FileIO):
    """A file on a disk with ``room`` bytes left: a write beyond it lands in part, then fails."""

    room = 0

    def __init__(self, path, mode, buffering=-1):
        super().__init__(path, mode)

    def write(self, data):
        if len(data) > FillingFile.room:
            written = super().write(bytes(data[:FillingFile.room]))
            FillingFile.room = 0
            if written:
                return written
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        FillingFile.room -= len(data)
        return super().write(data)


def _written_until_failure(writer, first=0):
    """Write numbered messages until the writer fails; returns (written, the error)."""
    written = []
    for i in range(first, first + 100_000):
        data = _noise(i)
        try:
            writer.write('/chatter', data, (i + 1) * SECOND // 10)
        except BagWriteError as error:
            return written, error
        written.append(('/chatter', data, (i + 1) * SECOND // 10))
    raise AssertionError('the disk never filled up')


def _assert_closed_at_last_whole_chunk(path, written, options):
    """Every file is whole and counted; what was written is there up to the lost chunk."""
    assert not (path / RESERVE_FILE).exists()
    metadata = read_metadata_file(path)
    for info in metadata.files:
        scan = scan_file(path / info.path)
        assert scan.complete and not scan.problems, scan.problems
        assert info.message_count == sum(scan.counts.values())
    theirs = _rosbags(path)
    ours, problems = _ours(path)
    assert problems == [] and ours == theirs
    assert theirs == written[:len(theirs)]                   # in order, nothing missing
    assert metadata.message_count == len(theirs)
    lost = sum(len(data) for _, data, _ in written[len(theirs):])
    assert lost <= options.chunk_size + len(written[-1][1])  # at most the chunk being filled
    return theirs


def test_a_write_that_fails_closes_the_bag_at_its_last_whole_chunk(tmp_path, monkeypatch):
    """A disk that fills up in the middle of a chunk: the torn part is cut, the bag closed."""
    options = WriterOptions(chunk_size=20_000, max_file_size=60_000, compression='none',
                            fsync=False)
    monkeypatch.setattr(writer_module, 'open', FillingFile, raising=False)
    release = BagWriter._release_reserve

    def release_reserve(writer):          # deleting the reserve gives its room back
        release(writer)
        FillingFile.room += writer_module.RESERVE_BYTES
    monkeypatch.setattr(BagWriter, '_release_reserve', release_reserve)
    FillingFile.room = 10_000_000
    path = tmp_path / 'bag'
    writer = _chatter_writer(path, options)
    FillingFile.room = 150_000          # torn in the third file
    written, error = _written_until_failure(writer)
    assert error.errno == errno.ENOSPC and 'closed after its last whole chunk' in str(error)
    assert writer.closed and isinstance(writer.failure, OSError)
    kept = _assert_closed_at_last_whole_chunk(path, written, options)
    assert len(read_metadata_file(path).files) == 3 and len(kept) > 40


def test_a_small_filesystem_that_fills_up_keeps_every_whole_chunk(small_filesystem):
    """A real full disk (tmpfs), no guard: the write fails with ENOSPC and the bag is whole."""
    disk = small_filesystem('2m')
    options = WriterOptions(chunk_size=64 * 1024, max_file_size=512 * 1024, compression='none')
    writer = _chatter_writer(disk / 'bag', options)
    written, error = _written_until_failure(writer)
    assert error.errno == errno.ENOSPC, error
    kept = _assert_closed_at_last_whole_chunk(disk / 'bag', written, options)
    assert len(read_metadata_file(disk / 'bag').files) >= 3 and len(kept) > 300


def test_retention_deletes_the_oldest_runs_first_and_never_the_current_one(small_filesystem):
    runs = small_filesystem('4m') / 'runs'
    current = runs / '20261222-120000'
    names = ['20261220-080000', '20261221-090000', '20261222-110000']
    for name in names + ['devices']:
        (runs / name).mkdir(parents=True)
        (runs / name / 'data').write_bytes(bytes(1024 * 1024))
    (runs / 'latest').symlink_to(runs / names[0])
    (current / 'bag').mkdir(parents=True)
    wanted = free_bytes(runs) + 1024 * 1024 + 1      # two runs must go
    deleted = delete_oldest_runs(current / 'bag', wanted)
    assert [p.name for p in deleted] == names[:2]
    assert sorted(p.name for p in runs.iterdir()) == [names[2], current.name, 'devices',
                                                      'latest']
    assert delete_oldest_runs(current / 'bag', 1 << 40) == [runs / names[2]]
    assert sorted(p.name for p in runs.iterdir()) == [current.name, 'devices', 'latest']
    assert delete_oldest_runs(runs / 'devices', 1 << 40) == []    # not in a run directory
