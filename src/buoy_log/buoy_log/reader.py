"""
Reading bags, including damaged ones (no rclpy).

Every .mcap file is read record by record from the start, so a file without footer (a
crash), a truncated file or one with a corrupt region still gives every message that can be
read: a chunk that fails its CRC or decompression is skipped, and after garbage the reader
resynchronises on the next chunk that verifies. Each problem is reported once, naming the
file and the byte offset.
"""
from dataclasses import dataclass, field
import io
import mmap
import os
from pathlib import Path
import re
import struct
import zlib

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Message, Metadata, Schema, Statistics
from mcap.stream_reader import get_chunk_data_stream

from .metadata import METADATA_FILE, MetadataError, read_metadata_file, TopicInfo
from .qos import load_profiles, QosError

MAGIC = b'\x89MCAP0\r\n'
RECORD_HEADER = struct.Struct('<BQ')
KNOWN_OPCODES = frozenset(int(op) for op in Opcode)
SPLIT_INDEX = re.compile(r'_(\d+)\.mcap$')


class BagError(Exception):
    """A bag that cannot be read at all (missing, not a bag)."""


@dataclass
class BagMessage:
    """One recorded message: raw CDR bytes and receive / send times in ns."""

    topic: str
    type: str  # noqa: A003 - rosbag2's field name
    data: bytes
    log_time: int
    publish_time: int


@dataclass
class FileScan:
    """What one pass over a .mcap file found."""

    path: Path
    schemas: dict = field(default_factory=dict)      # id -> Schema
    channels: dict = field(default_factory=dict)     # id -> Channel
    counts: dict = field(default_factory=dict)       # channel id -> messages read
    metadata: list = field(default_factory=list)     # Metadata records
    statistics: Statistics = None
    complete: bool = False                            # footer and trailing magic found
    first_time: int = None                            # ns, earliest message log time
    last_time: int = None                             # ns, latest message log time
    problems: list = field(default_factory=list)


CHUNK_COMPRESSIONS = ('', 'zstd', 'lz4')


def _decompress(chunk):
    """Return the uncompressed content of a chunk (mcap's decompression; no CRC check)."""
    if chunk.compression not in CHUNK_COMPRESSIONS:
        raise ValueError(f"unknown chunk compression '{chunk.compression}'")
    stream, length = get_chunk_data_stream(chunk)
    return stream.read(length)


def _parse(opcode, body):
    stream = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.SCHEMA:
        return Schema.read(stream)
    if opcode == Opcode.CHANNEL:
        return Channel.read(stream)
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    if opcode == Opcode.METADATA:
        return Metadata.read(stream)
    if opcode == Opcode.STATISTICS:
        return Statistics.read(stream)
    if opcode == Opcode.CHUNK:
        return Chunk.read(stream)
    return None


def _chunk_records(data):
    """(record or exception) from the uncompressed content of a chunk, stopping at damage."""
    position = 0
    while position < len(data):
        if position + RECORD_HEADER.size > len(data):
            yield ValueError('chunk content ends inside a record header')
            return
        opcode, length = RECORD_HEADER.unpack_from(data, position)
        body = data[position + RECORD_HEADER.size:position + RECORD_HEADER.size + length]
        if len(body) < length:
            yield ValueError('chunk content ends inside a record')
            return
        try:
            record = _parse(opcode, body)
        except Exception as error:  # any decoding failure of damaged bytes
            yield ValueError(f'unreadable record in chunk ({error!r})')
            return
        if record is not None:
            yield record
        position += RECORD_HEADER.size + length


def _valid_chunk_at(data, position):
    """
    Return a Chunk record starting at `position` whose content decompresses and verifies.

    Or None.
    """
    if data[position] != Opcode.CHUNK or position + RECORD_HEADER.size > len(data):
        return None
    _, length = RECORD_HEADER.unpack_from(data, position)
    end = position + RECORD_HEADER.size + length
    if end > len(data) or length < 40:
        return None
    try:
        chunk = _parse(Opcode.CHUNK, data[position + RECORD_HEADER.size:end])
        content = _decompress(chunk)
    except Exception:  # noqa: BLE001 - a candidate that is not a chunk
        return None
    if chunk.uncompressed_crc == 0 or zlib.crc32(content) != chunk.uncompressed_crc:
        return None
    return end


def _resynchronise(data, start):
    """Offset of the next verifiable chunk after `start`, or None."""
    position = data.find(bytes([Opcode.CHUNK]), start)
    while position != -1:
        if _valid_chunk_at(data, position) is not None:
            return position
        position = data.find(bytes([Opcode.CHUNK]), position + 1)
    return None


def iter_file(scan):
    """Yield (channel, schema, Message) of every readable message of scan.path, filling `scan`."""
    path = scan.path
    with open(path, 'rb') as stream:
        size = os.fstat(stream.fileno()).st_size
        if size < len(MAGIC):
            scan.problems.append(f'{path}: not an MCAP file ({size} bytes)')
            return
        with mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ) as data:
            if data[:len(MAGIC)] != MAGIC:
                scan.problems.append(f'{path}: not an MCAP file (bad magic at byte 0)')
                return
            yield from _iter_records(scan, data)


def _iter_records(scan, data):
    path = scan.path
    position = len(MAGIC)
    while position < len(data):
        problem = None
        if position + RECORD_HEADER.size > len(data):
            problem = 'file ends inside a record header (truncated)'
        else:
            opcode, length = RECORD_HEADER.unpack_from(data, position)
            end = position + RECORD_HEADER.size + length
            if opcode not in KNOWN_OPCODES:
                problem = f'unknown record opcode 0x{opcode:02x} (corrupt data)'
            elif end > len(data):
                problem = f'record of {length} bytes runs past the end of the file (truncated)'
        if problem is None and opcode == Opcode.FOOTER:
            scan.complete = end + len(MAGIC) == len(data) and data[end:] == MAGIC
            if not scan.complete:
                scan.problems.append(
                    f'{path}: footer at byte {position} not followed by the end magic'
                )
            return
        if problem is None:
            try:
                record = _parse(opcode, data[position + RECORD_HEADER.size:end])
                records = [record]
                if isinstance(record, Chunk):
                    content = _decompress(record)
                    if record.uncompressed_crc and zlib.crc32(content) != record.uncompressed_crc:
                        raise ValueError('CRC mismatch')
                    records = list(_chunk_records(content))
            except Exception as error:  # damaged bytes fail in many ways
                problem = f'unreadable {Opcode(opcode).name.lower()} record ({error})'
            else:
                for inner in records:
                    if isinstance(inner, Exception):
                        scan.problems.append(f'{path}: chunk at byte {position}: {inner}')
                        break
                    message = _file_record(scan, inner, position)
                    if message is not None:
                        yield message
                position = end
                continue
        following = _resynchronise(data, position + 1)
        if following is None:
            scan.problems.append(
                f'{path}: {problem} at byte {position}; nothing readable after it'
            )
            return
        scan.problems.append(f'{path}: {problem} at byte {position}; '
                             f'{following - position} bytes skipped')
        position = following
    scan.problems.append(f'{path}: no footer (the recording was not closed)')


def _file_record(scan, record, where):
    """Note a schema/channel/metadata record; return (channel, schema, message) for a message."""
    if isinstance(record, Schema):
        scan.schemas[record.id] = record
    elif isinstance(record, Channel):
        scan.channels[record.id] = record
    elif isinstance(record, Metadata):
        scan.metadata.append(record)
    elif isinstance(record, Statistics):
        scan.statistics = record
    elif isinstance(record, Message):
        channel = scan.channels.get(record.channel_id)
        if channel is None:
            scan.problems.append(
                f'{scan.path}: message at byte {where} names unknown channel {record.channel_id}')
            return None
        scan.counts[record.channel_id] = scan.counts.get(record.channel_id, 0) + 1
        if scan.first_time is None:
            scan.first_time = scan.last_time = record.log_time
        scan.first_time = min(scan.first_time, record.log_time)
        scan.last_time = max(scan.last_time, record.log_time)
        return channel, scan.schemas.get(channel.schema_id), record
    return None


def scan_file(path):
    """Read one .mcap file through and return what it holds (FileScan)."""
    scan = FileScan(Path(path))
    for _ in iter_file(scan):
        pass
    return scan


def topic_of(channel, schema):
    """Return the TopicInfo of an MCAP channel written the rosbag2 way."""
    try:
        profiles = load_profiles(channel.metadata.get('offered_qos_profiles', ''))
    except QosError:
        profiles = []
    return TopicInfo(channel.topic, schema.name if schema else '', profiles,
                     channel.metadata.get('topic_type_hash', ''), channel.message_encoding)


def _split_index(path):
    match = SPLIT_INDEX.search(path.name)
    return (int(match.group(1)) if match else -1, path.name)


class BagReader:
    """A bag directory (metadata.yaml + .mcap files) or a single .mcap file."""

    def __init__(self, path):
        self.path = Path(path)
        self.problems = []
        self.metadata = None
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag (file or directory)')
        if self.path.is_file():
            self.directory = self.path.parent
            self.files = [self.path]
            return
        self.directory = self.path
        try:
            self.metadata = read_metadata_file(self.path)
            self.files = [self.path / f.path for f in self.metadata.files]
            for missing in [f for f in self.files if not f.is_file()]:
                self.problems.append(f'{missing}: listed in {METADATA_FILE} but missing')
            self.files = [f for f in self.files if f.is_file()]
        except MetadataError as error:
            self.problems.append(f'{error}; reading the .mcap files found in the directory '
                                 '(`bag recover` rebuilds it, as `ros2 bag reindex` does)')
            self.files = sorted(self.path.glob('*.mcap'), key=_split_index)
        if not self.files:
            raise BagError(f'{self.path}: no .mcap file in the bag')

    def _note(self, scan):
        for problem in scan.problems:
            if problem not in self.problems:
                self.problems.append(problem)

    def messages(self, topics=None, start=None, end=None):
        """
        Every readable message in recording order, optionally of some topics / in [start.

        End).
        """
        for path in self.files:
            scan = FileScan(path)
            for channel, schema, message in iter_file(scan):
                if topics is not None and channel.topic not in topics:
                    continue
                if (start is not None and message.log_time < start) or \
                        (end is not None and message.log_time >= end):
                    continue
                yield BagMessage(channel.topic, schema.name if schema else '',
                                 message.data, message.log_time, message.publish_time)
            self._note(scan)

    def scans(self):
        """Return the FileScan of every file (reads everything once)."""
        result = []
        for path in self.files:
            scan = scan_file(path)
            self._note(scan)
            result.append(scan)
        return result

    def topics(self, scans=None):
        """{name: TopicInfo}, {name: message count} and {type: schema text} over all files."""
        topics, counts, definitions = {}, {}, {}
        for scan in scans if scans is not None else self.scans():
            for channel_id, channel in scan.channels.items():
                schema = scan.schemas.get(channel.schema_id)
                topics.setdefault(channel.topic, topic_of(channel, schema))
                counts[channel.topic] = counts.get(channel.topic, 0) + scan.counts.get(
                    channel_id, 0
                )
                if schema is None or not schema.data:
                    problem = (f'{scan.path}: topic {channel.topic} has no message definition '
                               '(unknown message type)')
                    if problem not in self.problems:
                        self.problems.append(problem)
                else:
                    definitions.setdefault(schema.name, schema.data.decode('utf-8', 'replace'))
        return topics, counts, definitions
