# The buoy stack on the official ROS 2 Jazzy image (Ubuntu 24.04, system ROS in /opt/ros/jazzy),
# built the way osrf's images build an overlay: rosdep installs what the package.xml files
# declare, colcon builds the workspace on /opt/ros/jazzy, an entry point sources both.
#   docker build -f docker/Dockerfile -t buoy .
#   docker run --rm -it buoy                      # the demo (./buoy demo)
#   docker run --rm -it buoy ./buoy test          # every test
FROM ros:jazzy

ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends \
        python3-venv python3-pip cmake g++ make \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /buoy
# The dependencies first (this layer is rebuilt only when a package changes). Ubuntu 24.04's
# pip refuses to install into the system Python (PEP 668) unless told to: rosdep's pip keys
# (mcap-ros2-support, rosbags) need it. rosdep/buoy.yaml defines the keys rosdistro lacks.
COPY src /buoy/src
COPY rosdep /buoy/rosdep
RUN apt-get update \
    && echo "yaml file:///buoy/rosdep/buoy.yaml" > /etc/ros/rosdep/sources.list.d/50-buoy.list \
    && rosdep update --rosdistro "$ROS_DISTRO" \
    && PIP_BREAK_SYSTEM_PACKAGES=1 rosdep install -y --rosdistro "$ROS_DISTRO" \
        --from-paths src --ignore-src \
    && rm -rf /var/lib/apt/lists/*

# The rest of the repository (.dockerignore keeps the host's .venv and workspace out). ./buoy
# sees /opt/ros/jazzy: it creates .venv on top of the system Python (system site packages)
# with the pins of requirements/python.txt and runs colcon with that Python, so the installed
# nodes' shebangs name .venv/bin/python3.
COPY . /buoy
RUN ./buoy build

ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
ENTRYPOINT ["/buoy/docker/entrypoint.sh"]
CMD ["./buoy", "demo"]
