description: >
  The buoy on a desk, on simulation time: the simulated plant (the dynamics, publishing
  /clock at the speed factor of config/sim.yaml, flying the emulated servo's and pump's
  actual positions and feeding the emulated sensors on pseudo-terminals), the five drivers
  talking to those devices exactly as they talk to the real ones, the mission node and the
  safety supervisor in front of the drivers, the frames node (the vehicle's static frames
  on /tf_static), and the recorder writing every topic to a bag stamped on simulation time.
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
      - $(find-pkg-share buoy_bringup)/config/sim.yaml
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
      - {port: $(env BUOY_DEVICE_DIR runs/devices)/wing}
  - name: ballast_driver
    package: buoy_drivers
    executable: ballast_driver
    respawn: true
    parameters:
      - $(find-pkg-share buoy_drivers)/config/drivers.yaml
      - {port: $(env BUOY_DEVICE_DIR runs/devices)/ballast}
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
      - $(find-pkg-share buoy_bringup)/config/sim.yaml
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
