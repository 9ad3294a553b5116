#!/bin/bash
# Entry point of the buoy image, as osrf's ros_entrypoint.sh: source the system ROS (the
# underlay), then the workspace built on it (the overlay), then run the command.
set -e
underlay=${BUOY_UNDERLAY:-/opt/ros/${ROS_DISTRO:-jazzy}}
overlay=${BUOY_OVERLAY:-/buoy/ros2_ws/install}
# shellcheck disable=SC1091
source "$underlay/setup.bash"
# shellcheck disable=SC1091
source "$overlay/setup.bash"
exec "$@"
