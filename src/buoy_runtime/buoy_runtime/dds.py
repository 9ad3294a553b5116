"""
Which network the stack's DDS uses, chosen by the environment variable ``BUOY_DDS``.

- ``loopback`` (the default): Fast DDS loads the profile ``share/buoy_runtime/dds/loopback.xml``
  and listens and sends on 127.0.0.1 and shared memory only; ``ROS_STATIC_PEERS`` and
  ``ROS_DISCOVERY_SERVER`` are ignored.
  No other host can discover the graph or publish to it.
- ``multihost``: Fast DDS as ROS configures it (``ROS_AUTOMATIC_DISCOVERY_RANGE``,
  ``ROS_STATIC_PEERS``, a profile of the user's own): every interface, for a shore station
  on a network the vehicle trusts.

:func:`apply_network_mode` writes the choice into the process environment before rclpy
starts; the node runtime, the graph launcher, the launch file and the tests call it, and
``./buoy`` exports the same variables for its shell commands. See docs/network.md.
"""
import os

from ament_index_python.packages import get_package_share_directory

MODE_VARIABLE = 'BUOY_DDS'
MODES = ('loopback', 'multihost')
DEFAULT_MODE = 'loopback'
# Fast DDS 2.14 (the Jazzy version) reads this variable; FASTDDS_DEFAULT_PROFILES_FILE is 3.x.
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
# 1: Fast DDS does not also load a DEFAULT_FASTRTPS_PROFILES.xml from the working directory.
SKIP_CWD_PROFILE_VARIABLE = 'SKIP_DEFAULT_XML_FILE'
# Remote peers that rmw_fastrtps or Fast DDS would contact even with the loopback profile.
REMOTE_PEER_VARIABLES = ('ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER')


def loopback_profile() -> str:
    """Path of the installed Fast DDS profile that keeps DDS on loopback and shared memory."""
    return os.path.join(get_package_share_directory('buoy_runtime'), 'dds', 'loopback.xml')


def network_mode(environ=os.environ) -> str:
    """Return the mode ``BUOY_DDS`` names (unset or empty: loopback); ValueError for others."""
    mode = environ.get(MODE_VARIABLE) or DEFAULT_MODE
    if mode not in MODES:
        raise ValueError(f'{MODE_VARIABLE}={mode!r}: expected one of {", ".join(MODES)}')
    return mode


def apply_network_mode(environ=os.environ) -> str:
    """
    Set ``environ`` for the chosen mode (before rclpy.init) and return the mode.

    loopback: ``FASTRTPS_DEFAULT_PROFILES_FILE`` is the loopback profile, whatever it was,
    ``SKIP_DEFAULT_XML_FILE=1`` keeps a stray profile in the working directory from
    overriding it, and the remote peers (``ROS_STATIC_PEERS``, ``ROS_DISCOVERY_SERVER``)
    are removed.
    multihost: the loopback profile is removed if it is the one set (inherited from a
    loopback parent); anything else is left as it is.
    """
    mode = network_mode(environ)
    profile = loopback_profile()
    if mode == 'loopback':
        if not os.path.isfile(profile):
            raise ValueError(f'the DDS profile {profile} is missing: rebuild buoy_runtime')
        environ[PROFILE_VARIABLE] = profile
        environ[SKIP_CWD_PROFILE_VARIABLE] = '1'
        for variable in REMOTE_PEER_VARIABLES:
            environ.pop(variable, None)
    else:
        inherited = environ.get(PROFILE_VARIABLE)
        if inherited and os.path.realpath(inherited) == os.path.realpath(profile):
            del environ[PROFILE_VARIABLE]
    return mode
