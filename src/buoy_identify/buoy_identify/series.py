"""
The signals of a mission bag that identification needs, as arrays (no rclpy).

What the vehicle itself measures: depth and pressure of the pressure port (``depth``), pitch
and pitch rate (``imu/data``), the wing's measured angle (``wing/state``) and the ballast's
measured volume (``ballast/state``); and, in a tank, a camera track of X from a CSV file.
Times are seconds from the bag's first message, on the clock the bag was recorded on: each
message's header stamp (when the sensor sampled), its log time where the stamp is zero.
"""
import csv
from dataclasses import dataclass
import math

from buoy_log.decode import DecodeError, Decoders
import numpy as np

DEPTH = 'buoy_msgs/msg/Depth'
IMU = 'sensor_msgs/msg/Imu'
WING = 'buoy_msgs/msg/WingState'
BALLAST = 'buoy_msgs/msg/BallastState'
SAMPLE_NS = 45_000_000   # ns: a topic's messages are read at most about 20 per second
PREFERRED = {DEPTH: 'depth', IMU: 'imu/data', WING: 'wing/state', BALLAST: 'ballast/state'}


class SeriesError(ValueError):
    """A bag or a track file that cannot give the signals identification needs."""


@dataclass(frozen=True)
class Signal:
    """Samples of one measured quantity: times (s) and values (SI units)."""

    time: np.ndarray
    value: np.ndarray

    def at(self, times):
        """Linear interpolation at ``times`` (held constant beyond the ends)."""
        return np.interp(times, self.time, self.value)


@dataclass(frozen=True)
class Record:
    """A trial's measured signals (see the module docstring); ``x`` is None without a track."""

    depth: Signal           # m, of the pressure port, positive down
    pitch: Signal           # rad, nose-down positive
    pitch_rate: Signal      # rad/s
    wing_angle: Signal      # rad, alpha_w
    ballast_volume: Signal  # m^3, + heavy
    x: Signal = None        # m, horizontal position from a track, or None
    pressure: Signal = None  # Pa, absolute, at the port, as the depth driver measured it

    @property
    def span(self):
        """(first, last) time (s) at which every signal has a sample."""
        signals = [self.depth, self.pitch, self.wing_angle, self.ballast_volume]
        return (max(s.time[0] for s in signals), min(s.time[-1] for s in signals))


def _preferred(topics, type_name):
    names = sorted(name for name, info in topics.items() if info.type == type_name)
    for name in names:
        if name.strip('/') == PREFERRED[type_name]:
            return name
    return names[0] if names else None


def _pitch(orientation):
    """REP 103 pitch (rad) of an orientation quaternion: nose-down positive (FLU, y left)."""
    q = orientation
    return math.asin(max(-1.0, min(1.0, 2.0 * (q.w * q.y - q.z * q.x))))


def read_record(reader, track=None):
    """
    Return the Record of ``reader``'s bag (a buoy_log BagReader), with the X ``track``.

    Raises SeriesError naming the bag and the missing topic when a signal is absent or
    has fewer than two samples.
    """
    topics, _, definitions = reader.topics()
    chosen = {}
    for type_name in PREFERRED:
        name = _preferred(topics, type_name)
        if name is None:
            raise SeriesError(f'{reader.path}: no {type_name} topic '
                              f'(expected {PREFERRED[type_name]!r}): cannot identify without it')
        chosen[name] = type_name
    decoders = Decoders(definitions)
    rows = {type_name: [] for type_name in PREFERRED}
    start = None
    last = {}
    for message in reader.messages():
        start = message.log_time if start is None else start
        type_name = chosen.get(message.topic)
        if type_name is None or message.log_time - last.get(type_name, -SAMPLE_NS) < SAMPLE_NS:
            continue
        last[type_name] = message.log_time
        try:
            decoded = decoders.decode(type_name, message.data)
        except DecodeError as error:
            reader.problems.append(f'{message.topic}: {error}')
            continue
        stamp = decoded.header.stamp.sec * 1_000_000_000 + decoded.header.stamp.nanosec
        t = ((stamp if stamp else message.log_time) - start) * 1e-9
        if type_name == DEPTH:
            rows[DEPTH].append((t, decoded.depth, decoded.pressure))
        elif type_name == IMU:
            rows[IMU].append((t, _pitch(decoded.orientation), decoded.angular_velocity.y))
        elif type_name == WING:
            rows[WING].append((t, decoded.angle))
        else:
            rows[BALLAST].append((t, decoded.volume))
    arrays = {}
    for type_name, values in rows.items():
        if len(values) < 2:
            raise SeriesError(f'{reader.path}: topic {PREFERRED[type_name]!r} has '
                              f'{len(values)} readable message(s): too few to identify from')
        arrays[type_name] = np.array(values, dtype=float)
    imu = arrays[IMU]
    return Record(depth=Signal(arrays[DEPTH][:, 0], arrays[DEPTH][:, 1]),
                  pressure=Signal(arrays[DEPTH][:, 0], arrays[DEPTH][:, 2]),
                  pitch=Signal(imu[:, 0], imu[:, 1]),
                  pitch_rate=Signal(imu[:, 0], imu[:, 2]),
                  wing_angle=Signal(arrays[WING][:, 0], arrays[WING][:, 1]),
                  ballast_volume=Signal(arrays[BALLAST][:, 0], arrays[BALLAST][:, 1]),
                  x=track)


def read_track(path):
    """
    Return the X track of a CSV file with header ``time,x`` (s from the bag's start, m).

    Lines starting with ``#`` are comments. Raises SeriesError naming the file and line of
    a wrong header, a non-number or times that do not increase.
    """
    rows = []
    try:
        with open(path, newline='', encoding='utf-8') as stream:
            lines = [(number, line) for number, line in enumerate(stream, 1)
                     if line.strip() and not line.lstrip().startswith('#')]
    except OSError as error:
        raise SeriesError(f'{path}: cannot read: {error.strerror}') from error
    if not lines:
        raise SeriesError(f'{path}: empty: expected a header "time,x" and rows')
    header_line, header = lines[0]
    if [cell.strip() for cell in header.split(',')] != ['time', 'x']:
        raise SeriesError(f'{path}:{header_line}: header must be "time,x", got {header.strip()!r}')
    for number, cells in zip((n for n, _ in lines[1:]),
                             csv.reader(line for _, line in lines[1:])):
        if len(cells) != 2:
            raise SeriesError(f'{path}:{number}: expected 2 columns (time, x), got {len(cells)}')
        try:
            t, x = float(cells[0]), float(cells[1])
        except ValueError:
            raise SeriesError(f'{path}:{number}: not numbers: {",".join(cells)!r}') from None
        if not (math.isfinite(t) and math.isfinite(x)):
            raise SeriesError(f'{path}:{number}: time and x must be finite')
        if rows and t <= rows[-1][0]:
            raise SeriesError(f'{path}:{number}: time {t:g} s does not increase')
        rows.append((t, x))
    if len(rows) < 2:
        raise SeriesError(f'{path}: fewer than two rows of time,x')
    data = np.array(rows)
    return Signal(data[:, 0], data[:, 1])
