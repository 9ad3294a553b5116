"""Mission phases and modes, numbered as buoy_msgs MissionState's constants (no ROS imports)."""
import enum


class Phase(enum.IntEnum):
    """MissionState.PHASE_*: the numbering is the message's and never changes."""

    IDLE = 0
    DESCENT = 1             # Argo: descent to park depth
    PARK = 2                # Argo: drift at park depth (dead band, buoyancy nudges)
    PROFILE_DESCENT = 3     # Argo: descent from park to profile depth
    ASCENT = 4              # profile ascent, or an ascent segment, to the surface
    SURFACE = 5             # at the surface for surface_time
    INFLECT = 6             # glider: pump reversing, wing flips when the motion reverses
    COMPLETE = 7
    ABORT = 8               # emergency ascent, latched until reset
    SELF_TEST = 9           # pre-dive: every sensor fresh, actuators answer
    MODE_SWITCH = 10        # wings rotating to the next segment's mode
    GLIDE_DIVE = 11
    GLIDE_CLIMB = 12
    RECOVERY = 13           # grounded: rise grounded_rise and hold there
    HOLD = 14               # hold segment: go to a depth and stay for a duration


class Mode(enum.IntEnum):
    """MissionState.MODE_*."""

    NONE = 0
    ARGO = 1
    GLIDER = 2


ACTIVE_PHASES = frozenset(Phase) - {Phase.IDLE, Phase.COMPLETE, Phase.ABORT}
MOVING_PHASES = frozenset({Phase.DESCENT, Phase.PROFILE_DESCENT, Phase.ASCENT,
                           Phase.GLIDE_DIVE, Phase.GLIDE_CLIMB})


def phase_name(value):
    """Lower-case name of a phase number ('park'), or 'phase N' for an unknown one."""
    try:
        return Phase(value).name.lower()
    except ValueError:
        return f'phase {value}'
