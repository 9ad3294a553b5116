"""
A rosbag2-compatible MCAP bag writer (no rclpy).

A bag is a directory holding metadata.yaml and <name>_<index>.mcap files. Each file has
profile `ros2`, one `ros2msg` schema per type, one `cdr` channel per topic with the
`offered_qos_profiles` and `topic_type_hash` metadata rosbag2 writes, zstd chunks, a
Statistics record and `rosbag2` metadata records (at open and at close, as rosbag2 does).
Chunks are closed after `chunk_interval_ns` or `chunk_size` bytes and flushed to disk, so a
crash loses at most the chunk being filled; `recover_bag` makes such a file whole again.
A file is split off, as rosbag2 does, before the message that finds it at `max_file_size`
bytes or more than `max_file_duration` after its first message.

A write that fails (disk full, I/O error) is undone to the file's last whole record; the bag
is then closed there (a `rosbag2` record counting what the file holds, a footer, then
metadata.yaml) and BagWriteError says so: everything written before it stays readable. The
room for that ending is held from the start by `.reserve` (RESERVE_BYTES) in the bag
directory, deleted when the bag closes.
"""
from dataclasses import dataclass
import os
from pathlib import Path

from mcap.data_stream import RecordBuilder
from mcap.records import DataEnd, Footer, Metadata
from mcap.writer import CompressionType, Writer

from .metadata import bag_dict, dump_record, FileInfo, ROSBAG2_RECORD, write_metadata_file
from .qos import dump_profiles
from .reader import MAGIC, scan_file

LIBRARY = 'buoy_log'
RESERVE_FILE = '.reserve'
RESERVE_BYTES = 256 * 1024   # room for the last file's ending and metadata.yaml on a full disk
COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
               'none': CompressionType.NONE}


class BagExistsError(FileExistsError):
    """The output bag directory exists already; a bag is never overwritten."""


class BagWriteError(OSError):
    """A write failed (disk full, I/O error): the bag was closed at its last whole record."""


class WholeRecordStream:
    """
    The file under an mcap Writer: each write lands whole, or is undone and raises.

    The Writer hands over whole records (a chunk, its indexes, a metadata record) in one write,
    so the file always ends at a record boundary, even when the disk fills up.
    """

    def __init__(self, path):
        self.file = open(path, 'xb', buffering=0)
        self.position = 0

    def write(self, data):
        """Write all of ``data``; on failure truncate back to where it started and raise."""
        view = memoryview(data)
        try:
            while view:
                view = view[self.file.write(view):]
        except OSError:
            self.truncate(self.position)
            raise
        self.position += len(data)
        return len(data)

    def truncate(self, position):
        """Cut the file back to ``position`` bytes and continue writing there."""
        os.ftruncate(self.file.fileno(), position)
        self.file.seek(position)
        self.position = position

    def tell(self):
        """Return the bytes written whole so far."""
        return self.position

    def flush(self):
        """Nothing is buffered: every write goes straight to the file."""

    def fileno(self):
        """Return the file descriptor."""
        return self.file.fileno()

    def close(self):
        """Close the file."""
        self.file.close()


@dataclass
class WriterOptions:
    """Storage options. Sizes in bytes, times in nanoseconds; 0 disables a limit."""

    max_file_size: int = 0
    max_file_duration: int = 0
    chunk_size: int = 1024 * 1024
    chunk_interval: int = 1_000_000_000
    compression: str = 'zstd'
    fsync: bool = True

    def __post_init__(self):
        if self.compression not in COMPRESSION:
            raise ValueError(f"compression '{self.compression}' is not one of "
                             f'{sorted(COMPRESSION)}')
        for name in ('max_file_size', 'max_file_duration', 'chunk_size', 'chunk_interval'):
            if getattr(self, name) < 0:
                raise ValueError(f'{name} must not be negative, got {getattr(self, name)}')
        if self.chunk_size == 0:
            raise ValueError('chunk_size must be positive')


class McapFile:
    """One open .mcap storage file of a bag."""

    def __init__(self, path, options, initial_metadata):
        self.path = Path(path)
        self.options = options
        self.stream = WholeRecordStream(self.path)
        self.writer = Writer(self.stream, chunk_size=options.chunk_size,
                             compression=COMPRESSION[options.compression])
        try:
            self.writer.start(profile='ros2', library=LIBRARY)
            self.writer.add_metadata(ROSBAG2_RECORD,
                                     {'serialized_metadata': dump_record(initial_metadata)})
        except OSError:
            self.stream.close()
            self.path.unlink()
            raise
        self.add_message = self.writer.add_message
        self.schema_ids = {}
        self.channel_ids = {}
        self.message_count = 0
        self.first_time = self.last_time = 0  # ns, earliest and latest log time written
        self.chunk_started = None     # log time of the first message of the open chunk
        self.data_end = None          # where the data section ends, once closing began

    def add_topic(self, topic, definition):
        """Register the schema (once per type) and the channel of ``topic``."""
        if definition.type_name not in self.schema_ids:
            self.schema_ids[definition.type_name] = self.writer.register_schema(
                definition.type_name, definition.encoding, definition.text.encode('utf-8'))
        self.channel_ids[topic.name] = self.writer.register_channel(
            topic.name, topic.serialization_format, self.schema_ids[definition.type_name],
            {'offered_qos_profiles': dump_profiles(topic.offered_qos_profiles),
             'topic_type_hash': topic.type_description_hash})

    @property
    def info(self):
        """Return the FileInfo of what has been written so far."""
        return FileInfo(self.path.name, self.first_time, self.last_time - self.first_time,
                        self.message_count)

    def write(self, channel_id, data, log_time, publish_time):
        """Append one message to channel ``channel_id`` (the recorder's hot path: keep it lean)."""
        self.add_message(channel_id, log_time, data, publish_time)
        if not self.message_count:
            self.first_time = self.last_time = log_time
        elif log_time > self.last_time:
            self.last_time = log_time
        elif log_time < self.first_time:
            self.first_time = log_time
        self.message_count += 1

    def flush(self):
        """Close the open chunk and push it to disk."""
        self.writer.flush()
        if self.options.fsync:
            os.fsync(self.stream.fileno())

    def size(self):
        """Return the bytes written so far."""
        return self.stream.tell()

    def close(self, final_metadata):
        """Write the final metadata record, finish and close the file."""
        self.data_end = self.stream.tell()
        self.writer.add_metadata(ROSBAG2_RECORD,
                                 {'serialized_metadata': dump_record(final_metadata)})
        self.writer.finish()
        if self.options.fsync:
            os.fsync(self.stream.fileno())
        self.stream.close()

    def end_after_failure(self, final_metadata):
        """
        Close the file after a failed write, at its last whole record, without the Writer.

        The ending is a `rosbag2` record, a data end and a footer without summary (readers then
        scan the file; `bag recover` adds the index). If even that does not fit, the file is
        left at its last whole record, as a crash would leave it.
        """
        if self.data_end is not None:
            self.stream.truncate(self.data_end)
        end = RecordBuilder()
        Metadata(ROSBAG2_RECORD, {'serialized_metadata': dump_record(final_metadata)}).write(end)
        DataEnd(0).write(end)
        Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(end)
        try:
            self.stream.write(end.end() + MAGIC)
            os.fsync(self.stream.fileno())
        finally:
            self.stream.close()


class BagWriter:
    """Writes one bag directory; refuses to touch an existing one."""

    def __init__(self, path, options=None):
        self.directory = Path(path)
        self.options = options or WriterOptions()
        if self.directory.exists():
            raise BagExistsError(f'{self.directory}: already exists; refusing to overwrite a bag')
        self.directory.mkdir(parents=True)
        self.topics = {}         # name -> TopicInfo
        self.definitions = {}    # name -> MessageDefinition
        self.counts = {}         # name -> messages written
        self.counts_closed = {}  # name -> messages in the closed files
        self.files = []          # FileInfo of closed files
        self.current = None
        self.failure = None      # the OSError that closed the bag early
        self.on_split = None     # called with (closed FileInfo, next file's path) at a split
        self._guarded(self._reserve)
        self._guarded(self._open_next_file)

    @property
    def name(self):
        """Return the name of the bag (its directory)."""
        return self.directory.name

    @property
    def closed(self):
        """Whether the bag takes no more messages: close() was called or a write failed."""
        return self.current is None

    def metadata(self):
        """Return the bag's metadata.yaml content now."""
        files = self.files + ([self.current.info] if self.current else [])
        return bag_dict(list(self.topics.values()), self.counts, files)

    def _reserve(self):
        """Hold RESERVE_BYTES of the filesystem (written, so really allocated) until close."""
        with open(self.directory / RESERVE_FILE, 'xb') as reserve:
            reserve.write(bytes(RESERVE_BYTES))
            reserve.flush()
            os.fsync(reserve.fileno())

    def _release_reserve(self):
        (self.directory / RESERVE_FILE).unlink(missing_ok=True)

    def _open_next_file(self):
        path = self.directory / f'{self.name}_{len(self.files)}.mcap'
        self.current = McapFile(path, self.options, self.metadata())
        for topic in self.topics.values():
            self.current.add_topic(topic, self.definitions[topic.name])

    def _guarded(self, operation, *args):
        """Run ``operation``; a failed write closes the bag at its last whole record."""
        try:
            return operation(*args)
        except BagWriteError:
            raise
        except OSError as error:
            raise self._failed(error) from error

    def add_topic(self, topic, definition):
        """Register a topic (TopicInfo) with its MessageDefinition before writing to it."""
        if topic.name in self.topics:
            raise ValueError(f"topic '{topic.name}' is already in the bag")
        if self.closed:
            raise ValueError(f'{self.directory}: the bag is closed')
        if not topic.type_description_hash:
            topic.type_description_hash = definition.type_hash
        self.topics[topic.name] = topic
        self.definitions[topic.name] = definition
        self.counts[topic.name] = 0
        self._guarded(self.current.add_topic, topic, definition)

    def write(self, topic_name, data, log_time, publish_time=None):
        """Append one serialized message; times in ns. Splits and closes chunks as configured."""
        try:
            self._write(topic_name, data, log_time, publish_time)
        except BagWriteError:
            raise
        except OSError as error:
            raise self._failed(error) from error

    def _write(self, topic_name, data, log_time, publish_time):
        current = self.current
        if current is None:
            raise ValueError(f'{self.directory}: the bag is closed')
        if current.message_count and self._should_split(current, log_time):
            self.split()
            current = self.current
        try:
            channel_id = current.channel_ids[topic_name]
        except KeyError:
            raise KeyError(f"topic '{topic_name}' was not added to the bag") from None
        current.write(channel_id, data, log_time,
                      log_time if publish_time is None else publish_time)
        self.counts[topic_name] += 1
        if current.chunk_started is None:
            current.chunk_started = log_time
        elif log_time - current.chunk_started >= self.options.chunk_interval:
            self.flush()

    def _should_split(self, current, log_time):
        """rosbag2's rule: the file reached max_file_size, or outlasted max_file_duration."""
        options = self.options
        return bool((options.max_file_size and current.size() >= options.max_file_size) or
                    (options.max_file_duration and
                     log_time - current.first_time > options.max_file_duration))

    def flush(self):
        """Close the open chunk now (a timer calls this so that an idle bag is on disk too)."""
        if self.current is None or self.current.chunk_started is None:
            return
        self._guarded(self.current.flush)
        self.current.chunk_started = None

    def split(self):
        """Close the current file and continue in the next one."""
        self._guarded(self._split)

    def _split(self):
        self._close_current()
        self._open_next_file()
        if self.on_split is not None:
            self.on_split(self.files[-1], self.current.path)

    def _close_current(self):
        self.current.close(self.metadata())
        self.files.append(self.current.info)
        self.counts_closed = dict(self.counts)
        self.current = None

    def close(self):
        """
        Finish the last file and write metadata.yaml; returns the metadata mapping.

        As rosbag2 does, metadata.yaml is written here only: a bag whose recorder died has
        none, so no tool trusts counts that were never true (`bag recover` writes it).
        """
        if self.current is None:
            return self.metadata()
        self._guarded(self._close)
        return self.metadata()

    def _close(self):
        self._close_current()
        self._release_reserve()
        write_metadata_file(self.directory, self.metadata())

    def _failed(self, error):
        """
        Close the bag after the failed write ``error``; return the BagWriteError to raise.

        What the files hold is what metadata.yaml then counts.
        """
        self.failure = error
        self._release_reserve()
        current, self.current = self.current, None
        self.counts = dict(self.counts_closed)
        if current is not None:
            scan = scan_file(current.path)
            for channel_id, count in scan.counts.items():
                topic = scan.channels[channel_id].topic
                self.counts[topic] = self.counts.get(topic, 0) + count
            first = scan.first_time or 0
            held = FileInfo(current.path.name, first, (scan.last_time or first) - first,
                            sum(scan.counts.values()))
            try:
                current.end_after_failure(bag_dict(list(self.topics.values()), self.counts,
                                                   self.files + [held]))
            except OSError:
                pass      # left at its last whole record: every chunk in it reads
            self.files.append(held)
        for name in self.topics:
            self.counts.setdefault(name, 0)
        try:
            write_metadata_file(self.directory, self.metadata())
        except OSError:
            pass          # no room even for metadata.yaml: `bag recover` writes it
        return BagWriteError(error.errno, f'{self.directory}: writing failed '
                             f'({error.strerror or error}); the bag is closed after its last '
                             'whole chunk')
