"""
Mission-log figures in the spirit of the paper's Figures 9-11 (no rclpy).

Each figure takes its data from whichever recorded topics can give it, chosen by message
type (ground truth buoy_msgs/PlantState preferred, measurements otherwise); a figure whose
data is absent is skipped with a one-line note.
"""
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .decode import DecodeError, Decoders  # noqa: E402
from .summary import constants  # noqa: E402

PLANT = 'buoy_msgs/msg/PlantState'
DEPTH = 'buoy_msgs/msg/Depth'
IMU = 'sensor_msgs/msg/Imu'
WING = 'buoy_msgs/msg/WingState'
BALLAST = 'buoy_msgs/msg/BallastState'
MISSION = 'buoy_msgs/msg/MissionState'
PHASE_NAMES = 'phase names'   # the series entry {phase value: name}, from the bag's definition
PHASE_COLOURS = {'idle': '#eeeeee', 'self test': '#e5e5e5', 'descent': '#c6dbef',
                 'park': '#9ecae1', 'profile descent': '#6baed6', 'ascent': '#fdd0a2',
                 'surface': '#c7e9c0', 'mode switch': '#bcbddc', 'glide dive': '#a1d99b',
                 'glide climb': '#fdae6b', 'inflect': '#dadaeb', 'hold': '#d9f0a3',
                 'recovery': '#fee391', 'complete': '#f0f0f0', 'abort': '#fcbba1'}
FIELDS = {
    PLANT: lambda m: (m.x, m.z, m.theta, m.u, m.w, m.wing_angle, m.net_buoyancy_mass),
    DEPTH: lambda m: (m.depth,),
    IMU: lambda m: (_pitch(m.orientation),),
    WING: lambda m: (m.angle,),
    BALLAST: lambda m: (m.volume,),
    MISSION: lambda m: (m.phase, m.target_depth),
}


def _pitch(q):
    """Pitch (rad) of a quaternion, about the body y axis."""
    return math.asin(max(-1.0, min(1.0, 2.0 * (q.w * q.y - q.z * q.x))))


def _choose(topics, type_name, preferred):
    """Return the topic of a type, the one named `preferred` first."""
    names = sorted(n for n, t in topics.items() if t.type == type_name)
    for name in names:
        if name.strip('/') == preferred:
            return name
    return names[0] if names else None


def load_series(reader):
    """{type: (t seconds from bag start, values array)} for the types the figures use."""
    topics, _, definitions = reader.topics()
    preferred = {PLANT: 'plant/state', DEPTH: 'depth', IMU: 'imu/data', WING: 'wing/state',
                 BALLAST: 'ballast/state', MISSION: 'mission/state'}
    chosen = {}
    for type_name, name in preferred.items():
        topic = _choose(topics, type_name, name)
        if topic is not None:
            chosen[topic] = type_name
    decoders = Decoders(definitions)
    rows = {t: ([], []) for t in chosen.values()}
    start = None
    failed = set()
    for message in reader.messages(topics=set(chosen)):
        start = message.log_time if start is None else start
        type_name = chosen[message.topic]
        if type_name in failed:
            continue
        try:
            values = FIELDS[type_name](decoders.decode(type_name, message.data))
        except (DecodeError, AttributeError) as error:
            reader.problems.append(f'{message.topic}: {error}')
            failed.add(type_name)
            continue
        rows[type_name][0].append(message.log_time)
        rows[type_name][1].append(values)
    series = {}
    for type_name, (times, values) in rows.items():
        if times:
            series[type_name] = ((np.array(times) - start) * 1e-9, np.array(values, dtype=float))
    series[PHASE_NAMES] = constants(definitions.get(MISSION, ''), 'PHASE')
    return series


def _shade_phases(axis, series):
    """Shade the mission phases behind a time plot; returns the legend handles."""
    if MISSION not in series:
        return []
    times, values = series[MISSION]
    phases = values[:, 0].astype(int)
    handles = {}
    begin = 0
    for i in range(1, len(phases) + 1):
        if i == len(phases) or phases[i] != phases[begin]:
            phase = phases[begin]
            end = times[i] if i < len(phases) else times[-1]
            name = series[PHASE_NAMES].get(phase, f'phase {phase}')
            patch = axis.axvspan(times[begin], end, color=PHASE_COLOURS.get(name, '#ffffff'),
                                 alpha=0.6, lw=0)
            handles.setdefault(phase, patch)
            begin = i
    for phase, patch in handles.items():
        patch.set_label(series[PHASE_NAMES].get(phase, f'phase {phase}'))
    return list(handles.values())


def _time_figure(series, title):
    figure, axis = plt.subplots(figsize=(10, 4.5), constrained_layout=True)
    _shade_phases(axis, series)
    axis.set_title(title)
    axis.set_xlabel('time since start of log (s)')
    axis.grid(True, alpha=0.4)
    return figure, axis


def figure_depth(series):
    """Depth (m, down) against time; (figure, None) or (None, why not)."""
    if PLANT in series:
        times, values, label = series[PLANT][0], series[PLANT][1][:, 1], 'depth (truth)'
    elif DEPTH in series:
        times, values, label = series[DEPTH][0], series[DEPTH][1][:, 0], 'depth (measured)'
    else:
        return None, 'no buoy_msgs/PlantState or buoy_msgs/Depth topic'
    figure, axis = _time_figure(series, 'Depth and mission phases')
    axis.plot(times, values, color='k', lw=1.4, label=label)
    if MISSION in series:
        axis.plot(series[MISSION][0], series[MISSION][1][:, 1], color='tab:red', lw=1,
                  ls='--', label='target depth')
    axis.invert_yaxis()
    axis.set_ylabel('depth (m, down)')
    axis.legend(loc='best', fontsize=8, ncol=2)
    return figure, None


def figure_trajectory(series):
    """Z (m, down) against X (m) from the ground truth; or (None, why not)."""
    if PLANT not in series:
        return (
            None,
            'no buoy_msgs/PlantState topic (horizontal position is known in simulation only)',
        )
    values = series[PLANT][1]
    figure, axis = plt.subplots(figsize=(8, 5), constrained_layout=True)
    axis.plot(values[:, 0], values[:, 1], color='tab:blue', lw=1.4)
    axis.plot(values[0, 0], values[0, 1], 'go', label='start')
    axis.plot(values[-1, 0], values[-1, 1], 'rs', label='end')
    axis.invert_yaxis()
    axis.set_title('Trajectory in the X-Z plane')
    axis.set_xlabel('X, horizontal (m)')
    axis.set_ylabel('Z, depth (m, down)')
    axis.grid(True, alpha=0.4)
    axis.legend(loc='best', fontsize=8)
    return figure, None


def figure_wing_buoyancy(series):
    """alpha_w (deg) and m0 (g) or ballast (mL) against time; or (None, why not)."""
    wing = (
        (series[PLANT][0], series[PLANT][1][:, 5], 'alpha_w (truth)')
        if PLANT in series
        else (
            (series[WING][0], series[WING][1][:, 0], 'alpha_w (measured)')
            if WING in series
            else None
        )
    )
    buoyancy = ((series[PLANT][0], series[PLANT][1][:, 6] * 1e3, 'net buoyancy mass m0 (g)')
                if PLANT in series else
                (series[BALLAST][0], series[BALLAST][1][:, 0] * 1e6, 'ballast volume (mL)')
                if BALLAST in series else None)
    if wing is None and buoyancy is None:
        return None, 'no PlantState, WingState or BallastState topic'
    figure, axis = _time_figure(series, 'Wing angle and net buoyancy')
    lines = []
    if wing is not None:
        lines += axis.plot(wing[0], np.degrees(wing[1]), color='tab:purple', lw=1.4, label=wing[2])
        axis.set_ylabel('alpha_w (deg)')
    if buoyancy is not None:
        other = axis.twinx() if wing is not None else axis
        lines += other.plot(buoyancy[0], buoyancy[1], color='tab:green', lw=1.4, label=buoyancy[2])
        other.set_ylabel(buoyancy[2])
    axis.legend(lines, [line.get_label() for line in lines], loc='best', fontsize=8)
    return figure, None


def figure_pitch(series):
    """Pitch (deg) against time; (figure, None) or (None, why not)."""
    if PLANT in series:
        times, values, label = series[PLANT][0], series[PLANT][1][:, 2], 'pitch theta (truth)'
    elif IMU in series:
        times, values, label = series[IMU][0], series[IMU][1][:, 0], 'pitch from IMU orientation'
    else:
        return None, 'no PlantState or sensor_msgs/Imu topic'
    figure, axis = _time_figure(series, 'Pitch')
    axis.plot(times, np.degrees(values), color='tab:orange', lw=1.4, label=label)
    axis.set_ylabel('pitch (deg)')
    axis.legend(loc='best', fontsize=8)
    return figure, None


def figure_velocity(series):
    """Body velocities (m/s) against time from the ground truth; or (None, why not)."""
    if PLANT not in series:
        return None, 'no buoy_msgs/PlantState topic (body velocities are known in simulation only)'
    times, values = series[PLANT]
    figure, axis = _time_figure(series, 'Forward and heave velocity')
    axis.plot(times, values[:, 3], color='tab:blue', lw=1.4, label='u, forward (surge)')
    axis.plot(times, values[:, 4], color='tab:red', lw=1.4, label='w, heave (down)')
    axis.set_ylabel('velocity (m/s)')
    axis.legend(loc='best', fontsize=8)
    return figure, None


FIGURES = (('depth', figure_depth), ('trajectory_xz', figure_trajectory),
           ('wing_buoyancy', figure_wing_buoyancy), ('pitch', figure_pitch),
           ('velocity', figure_velocity))


def plot_bag(reader, out_dir):
    """Write the PNG figures; returns (written paths, notes on skipped figures)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    series = load_series(reader)
    written, notes = [], []
    for name, make in FIGURES:
        figure, why_not = make(series)
        if figure is None:
            notes.append(f'{name}: skipped, {why_not}')
            continue
        path = out_dir / f'{name}.png'
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    return written, notes
