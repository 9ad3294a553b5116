description: >
  The buoy on the vehicle: the five drivers on the real serial ports (udev names
  /dev/buoy/<device>, or BUOY_<DEVICE>_PORT), the mission node, the safety supervisor in
  front of the drivers, the frames node (the vehicle's static frames on /tf_static), and
  the recorder writing every topic to a bag; with
  BUOY_FOXGLOVE=true also the Foxglove bridge (the topics live on ws://127.0.0.1:8765).
  Wall-clock time: there is no plant and no /clock.
grace_period: 5.0
use_sim_time: false
nodes:
  - name: depth_driver
    package: buoy_drivers
    executable: depth_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_DEPTH_PORT /dev/buoy/depth)}
  - name: imu_driver
    package: buoy_drivers
    executable: imu_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_IMU_PORT /dev/buoy/imu)}
  - name: hull_driver
    package: buoy_drivers
    executable: hull_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_HULL_PORT /dev/buoy/hull)}
  - name: wing_driver
    package: buoy_drivers
    executable: wing_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_WING_PORT /dev/buoy/wing)}
  - name: ballast_driver
    package: buoy_drivers
    executable: ballast_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_BALLAST_PORT /dev/buoy/ballast)}
  - name: safety
    package: buoy_control
    executable: safety
    respawn: true               # a respawned supervisor restores the latch from mission/state
    parameters:
      - $(find-pkg-share buoy_control)/config/control.yaml
  - name: mission
    package: buoy_control
    executable: mission
    respawn: true
    parameters:
      - $(find-pkg-share buoy_control)/config/control.yaml
  - name: frames
    package: buoy_bringup
    executable: frames
    respawn: true               # /tf_static is transient local: it lives with this node
  - name: recorder
    package: buoy_log
    executable: recorder
    respawn: true
    parameters:
      - $(find-pkg-share buoy_bringup)/config/vehicle.yaml
      # BUOY_BAG names the bag directory; unset: rosbag2_<date>-<time> in the working directory.
      - {output: $(env BUOY_BAG )}
  - name: foxglove_bridge
    package: buoy_log
    executable: foxglove_bridge
    # Opt-in: BUOY_FOXGLOVE=true starts it (live topics for Foxglove, ws://127.0.0.1:8765);
    # BUOY_FOXGLOVE_ADDRESS=0.0.0.0 opens it to the network (docs/network.md).
    enabled: $(env BUOY_FOXGLOVE false)
    respawn: true
    parameters:
      - {address: $(env BUOY_FOXGLOVE_ADDRESS 127.0.0.1)}
