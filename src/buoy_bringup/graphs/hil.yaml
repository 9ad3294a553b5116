description: >
  Hardware in the loop on the bench: the real wing servo and ballast pump on their serial
  ports (udev names /dev/buoy/wing and /dev/buoy/ballast, or BUOY_WING_PORT and
  BUOY_BALLAST_PORT) with their drivers; the plant flies the angle and volume those drivers
  report and emulates the depth transmitter, IMU and hull board on pseudo-terminals for
  their drivers; the frames node; the recorder. Real time (speed 1), on the plant's
  /clock.
grace_period: 5.0
use_sim_time: true
nodes:
  - name: plant
    package: buoy_sim
    executable: plant
    required: true
    use_sim_time: false         # the plant is the clock
    parameters:
      - $(find-pkg-share buoy_sim)/config/plant.yaml
      - $(find-pkg-share buoy_bringup)/config/hil.yaml
      - {device_dir: $(env BUOY_DEVICE_DIR runs/devices)}
  - name: depth_driver
    package: buoy_drivers
    executable: depth_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_DEVICE_DIR runs/devices)/depth}
  - name: imu_driver
    package: buoy_drivers
    executable: imu_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_DEVICE_DIR runs/devices)/imu}
  - name: hull_driver
    package: buoy_drivers
    executable: hull_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_DEVICE_DIR runs/devices)/hull}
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
      - $(find-pkg-share buoy_bringup)/config/hil.yaml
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
