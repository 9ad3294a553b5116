"""
rosbag2 bag metadata (version 9, as Jazzy writes it).

Metadata.yaml and the MCAP `rosbag2` record.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path

import yaml

from .qos import load_profiles, QosError

METADATA_FILE = 'metadata.yaml'
METADATA_VERSION = 9
ROOT_KEY = 'rosbag2_bagfile_information'
ROSBAG2_RECORD = 'rosbag2'   # name of the MCAP metadata record holding serialized_metadata


class MetadataError(ValueError):
    """metadata.yaml is missing, unreadable or not a rosbag2 description."""


@dataclass
class TopicInfo:
    """One recorded topic: what rosbag2 calls topic metadata."""

    name: str
    type: str  # noqa: A003  - noqa: A003 - rosbag2's field name
    offered_qos_profiles: list = field(default_factory=list)
    type_description_hash: str = ''
    serialization_format: str = 'cdr'

    def to_dict(self):
        """Return the topic as rosbag2's metadata.yaml has it."""
        return {'name': self.name, 'type': self.type,
                'serialization_format': self.serialization_format,
                'offered_qos_profiles': [p.to_dict() for p in self.offered_qos_profiles],
                'type_description_hash': self.type_description_hash}


@dataclass
class FileInfo:
    """One storage file of a bag and the messages it holds."""

    path: str                 # relative to the bag directory
    starting_time: int = 0    # ns since epoch of the first message
    duration: int = 0         # ns from the first to the last message
    message_count: int = 0


def ros_distro():
    """Return the ROS distribution to record (ROS_DISTRO, else 'jazzy')."""
    return os.environ.get('ROS_DISTRO', 'jazzy')


def bag_dict(topics, counts, files):
    """
    Return the BagMetadata mapping: topics (list of TopicInfo), counts {topic: n}.

    Files [FileInfo].
    """
    with_messages = [f for f in files if f.message_count]
    start = min((f.starting_time for f in with_messages), default=0)
    end = max((f.starting_time + f.duration for f in with_messages), default=0)
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': end - start},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(counts.get(t.name, 0) for t in topics),
        'topics_with_message_count': [
            {'topic_metadata': t.to_dict(), 'message_count': counts.get(t.name, 0)}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [{'path': f.path,
                   'starting_time': {'nanoseconds_since_epoch': f.starting_time},
                   'duration': {'nanoseconds': f.duration},
                   'message_count': f.message_count} for f in files],
        'custom_data': {},
        'ros_distro': ros_distro(),
    }


def dump_record(metadata):
    """`serialized_metadata` of the MCAP metadata record named `rosbag2`."""
    return yaml.safe_dump(metadata, sort_keys=False, default_flow_style=False)


def write_metadata_file(directory, metadata):
    """Write metadata.yaml atomically (a crash leaves the old file or the new one)."""
    path = Path(directory) / METADATA_FILE
    temporary = path.with_suffix('.yaml.tmp')
    with open(temporary, 'w', encoding='utf-8') as out:
        yaml.safe_dump({ROOT_KEY: metadata}, out, sort_keys=False, default_flow_style=False)
        out.flush()
        os.fsync(out.fileno())
    os.replace(temporary, path)


@dataclass
class BagMetadata:
    """metadata.yaml, parsed."""

    version: int
    topics: list          # TopicInfo
    counts: dict          # topic -> message count
    files: list           # FileInfo
    starting_time: int
    duration: int
    message_count: int


def read_metadata_file(directory):
    """Parse <directory>/metadata.yaml; MetadataError naming the file and the problem."""
    path = Path(directory) / METADATA_FILE
    if not path.is_file():
        raise MetadataError(f'{path}: no such file')
    try:
        root = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise MetadataError(f"{path}: not valid YAML ({' '.join(str(error).split())})") from error
    if not isinstance(root, dict) or not isinstance(root.get(ROOT_KEY), dict):
        raise MetadataError(f'{path}: no {ROOT_KEY} mapping')
    node = root[ROOT_KEY]
    try:
        version = int(node['version'])
        if node.get('storage_identifier') != 'mcap':
            raise MetadataError(f"{path}: storage '{node.get('storage_identifier')}' is not mcap")
        topics, counts = [], {}
        for entry in node['topics_with_message_count'] or []:
            meta = entry['topic_metadata']
            topic = TopicInfo(meta['name'], meta['type'],
                              load_profiles(meta.get('offered_qos_profiles', [])),
                              meta.get('type_description_hash', ''),
                              meta.get('serialization_format', 'cdr'))
            topics.append(topic)
            counts[topic.name] = int(entry['message_count'])
        files = []
        for entry in node.get('files') or []:
            files.append(FileInfo(entry['path'],
                                  int(entry['starting_time']['nanoseconds_since_epoch']),
                                  int(entry['duration']['nanoseconds']),
                                  int(entry['message_count'])))
        if not files:
            files = [FileInfo(p) for p in node['relative_file_paths']]
        return BagMetadata(version, topics, counts, files,
                           int(node['starting_time']['nanoseconds_since_epoch']),
                           int(node['duration']['nanoseconds']), int(node['message_count']))
    except (KeyError, TypeError, ValueError, QosError) as error:
        if isinstance(error, MetadataError):
            raise
        raise MetadataError(f'{path}: malformed rosbag2 metadata ({error!r})') from error
