"""
A rosbag2-compatible MCAP bag writer (no rclpy).

A bag is a directory holding metadata.yaml and <name>_<index>.mcap files. Each file has
profile `ros2`, one `ros2msg` schema per type, one `cdr` channel per topic with the
`offered_qos_profiles` and `topic_type_hash` metadata rosbag2 writes, zstd chunks, a
Statistics record and `rosbag2` metadata records (at open and at close, as rosbag2 does).
Chunks are closed after `chunk_interval_ns` or `chunk_size` bytes and flushed to disk, so a
crash loses at most the chunk being filled; `recover_bag` makes such a file whole again.
"""
from dataclasses import dataclass
import os
from pathlib import Path

from mcap.writer import CompressionType, Writer

from .metadata import bag_dict, dump_record, FileInfo, ROSBAG2_RECORD, write_metadata_file
from .qos import dump_profiles

LIBRARY = 'buoy_log'
COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
               'none': CompressionType.NONE}


class BagExistsError(FileExistsError):
    """The output bag directory exists already; a bag is never overwritten."""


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
        self.stream = open(self.path, 'xb')
        self.writer = Writer(self.stream, chunk_size=options.chunk_size,
                             compression=COMPRESSION[options.compression])
        self.writer.start(profile='ros2', library=LIBRARY)
        self.writer.add_metadata(ROSBAG2_RECORD,
                                 {'serialized_metadata': dump_record(initial_metadata)})
        self.add_message = self.writer.add_message
        self.schema_ids = {}
        self.channel_ids = {}
        self.message_count = 0
        self.first_time = self.last_time = 0  # ns, earliest and latest log time written
        self.chunk_started = None     # log time of the first message of the open chunk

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
        self.writer.add_metadata(ROSBAG2_RECORD,
                                 {'serialized_metadata': dump_record(final_metadata)})
        self.writer.finish()
        self.stream.flush()
        if self.options.fsync:
            os.fsync(self.stream.fileno())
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
        self.files = []          # FileInfo of closed files
        self.current = None
        self._open_next_file()

    @property
    def name(self):
        """Return the name of the bag (its directory)."""
        return self.directory.name

    def metadata(self):
        """Return the bag's metadata.yaml content now."""
        files = self.files + ([self.current.info] if self.current else [])
        return bag_dict(list(self.topics.values()), self.counts, files)

    def _open_next_file(self):
        path = self.directory / f'{self.name}_{len(self.files)}.mcap'
        self.current = McapFile(path, self.options, self.metadata())
        for topic in self.topics.values():
            self.current.add_topic(topic, self.definitions[topic.name])

    def add_topic(self, topic, definition):
        """Register a topic (TopicInfo) with its MessageDefinition before writing to it."""
        if topic.name in self.topics:
            raise ValueError(f"topic '{topic.name}' is already in the bag")
        if not topic.type_description_hash:
            topic.type_description_hash = definition.type_hash
        self.topics[topic.name] = topic
        self.definitions[topic.name] = definition
        self.counts[topic.name] = 0
        self.current.add_topic(topic, definition)

    def write(self, topic_name, data, log_time, publish_time=None):
        """Append one serialized message; times in ns. Splits and closes chunks as configured."""
        options = self.options
        current = self.current
        if options.max_file_duration and current.message_count and \
                log_time - current.first_time >= options.max_file_duration:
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
        elif log_time - current.chunk_started >= options.chunk_interval:
            self.flush()
        if options.max_file_size and current.size() >= options.max_file_size:
            self.split()

    def flush(self):
        """Close the open chunk now (a timer calls this so that an idle bag is on disk too)."""
        if self.current.chunk_started is None:
            return
        self.current.flush()
        self.current.chunk_started = None

    def split(self):
        """Close the current file and continue in the next one."""
        self.current.close(self.metadata())
        self.files.append(self.current.info)
        self.current = None
        self._open_next_file()

    def close(self):
        """
        Finish the last file and write metadata.yaml; returns the metadata mapping.

        As rosbag2 does, metadata.yaml is written here only: a bag whose recorder died has
        none, so no tool trusts counts that were never true (`bag recover` writes it).
        """
        if self.current is None:
            return self.metadata()
        self.current.close(self.metadata())
        self.files.append(self.current.info)
        self.current = None
        metadata = self.metadata()
        write_metadata_file(self.directory, metadata)
        return metadata
