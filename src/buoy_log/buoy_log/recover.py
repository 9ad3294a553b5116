"""
Make a bag whole again after a crash, a power cut or damage (no rclpy).

Every .mcap file that is not complete (no footer) or has unreadable parts is read chunk by
chunk; all readable schemas, channels and messages are written to a new, complete file that
replaces it (the original is kept beside it as <file>.damaged), with a `rosbag2` metadata
record counting what it now holds. metadata.yaml is then rewritten from what the files
really hold (a recorder that died wrote none: rosbag2, too, writes it at close only).
"""
from dataclasses import dataclass, field
import os
from pathlib import Path

from mcap.writer import CompressionType, Writer

from .metadata import bag_dict, dump_record, FileInfo, ROSBAG2_RECORD, write_metadata_file
from .reader import BagReader, FileScan, iter_file, scan_file, topic_of
from .writer import LIBRARY, RESERVE_FILE


@dataclass
class RecoveryReport:
    """What recover_bag did."""

    rewritten: dict = field(default_factory=dict)   # file name -> messages recovered
    problems: list = field(default_factory=list)    # what was wrong, per file
    metadata_written: bool = False

    @property
    def changed(self):
        """Whether anything was rewritten."""
        return bool(self.rewritten) or self.metadata_written


def _rewrite(path, chunk_size=1024 * 1024):
    """Copy every readable record of `path` into a complete file; returns (FileScan, count)."""
    temporary = path.with_name(path.name + '.recovering')
    scan = FileScan(path)
    schema_ids, channel_ids = {}, {}
    topics, counts = {}, {}
    written = 0
    with open(temporary, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library=LIBRARY)
        for channel, schema, message in iter_file(scan):
            if channel.id not in channel_ids:
                schema_key = schema.id if schema else 0
                if schema is not None and schema_key not in schema_ids:
                    schema_ids[schema_key] = writer.register_schema(
                        schema.name, schema.encoding, schema.data)
                channel_ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schema_ids.get(schema_key, 0),
                    dict(channel.metadata))
                topics.setdefault(channel.topic, topic_of(channel, schema))
            writer.add_message(channel_ids[channel.id], message.log_time, message.data,
                               message.publish_time, message.sequence)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            written += 1
        for record in scan.metadata:
            if record.name != ROSBAG2_RECORD:   # the old one counts what the file held then
                writer.add_metadata(record.name, dict(record.metadata))
        first = scan.first_time or 0
        held = FileInfo(path.name, first, (scan.last_time or 0) - first, written)
        writer.add_metadata(ROSBAG2_RECORD, {'serialized_metadata': dump_record(
            bag_dict(list(topics.values()), counts, [held]))})
        writer.finish()
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(path, path.with_name(path.name + '.damaged'))
    os.replace(temporary, path)
    return scan, written


def recover_bag(path):
    """Recover a bag directory (or one .mcap file); returns a RecoveryReport."""
    reader = BagReader(path)
    report = RecoveryReport(problems=list(reader.problems))
    for file_path in reader.files:
        scan = scan_file(file_path)
        if scan.complete and not scan.problems:
            continue
        report.problems.extend(scan.problems)
        _, written = _rewrite(file_path)
        report.rewritten[file_path.name] = written
    if Path(path).is_dir() and (report.rewritten or reader.metadata is None or reader.problems):
        (Path(path) / RESERVE_FILE).unlink(missing_ok=True)   # the dead recorder's room
        write_metadata_file(path, _metadata_of(reader.files))
        report.metadata_written = True
    return report


def _metadata_of(files):
    """Bag metadata recomputed from the files' contents."""
    topics, counts, infos = {}, {}, []
    for file_path in files:
        scan = scan_file(file_path)
        for channel_id, channel in scan.channels.items():
            topic = topics.setdefault(channel.topic,
                                      topic_of(channel, scan.schemas.get(channel.schema_id)))
            counts[topic.name] = counts.get(topic.name, 0) + scan.counts.get(channel_id, 0)
        total = sum(scan.counts.values())
        first = scan.first_time or 0
        infos.append(FileInfo(Path(file_path).name, first,
                              (scan.last_time or 0) - first, total))
    return bag_dict(list(topics.values()), counts, infos)
