# Parameters of the five serial drivers (buoy_drivers), keyed by node name.
# Every parameter is listed with its default; ranges and meaning: src/buoy_drivers/README.md.
# Ports name the emulated devices that the `plant` node (or `device_emulators`) creates in runs/devices
# (relative to the working directory). On the vehicle, point them at the stable udev
# links instead, e.g. /dev/serial/by-id/usb-FTDI_..._depth-if00-port0.
depth_driver:
  ros__parameters:
    port: runs/devices/depth
    baudrate: 9600
    rate_hz: 10.0               # polls of channel P1 per second
    timeout: 1.0                # s of silence before STALE
    reconnect_period: 0.2       # s between attempts to reopen a lost port
    startup_grace: 10.0          # s a missing port at start-up is normal (INFO), then ERROR
    warn_hold: 5.0              # s an error keeps the status at WARN
    hardware_id: depth
    frame_id: pressure_link
    autostart: true
    address: 1                  # KELLER bus address (250 = transparent)
    atmospheric_pressure: 101325.0   # Pa
    water_density: 1025.0            # kg/m^3
    gravity: 9.80665                 # m/s^2
    pressure_offset: 0.0             # Pa, added to the measured pressure
    pressure_stddev: 100.0           # Pa

imu_driver:
  ros__parameters:
    port: runs/devices/imu
    baudrate: 115200
    rate_hz: 50.0               # VN-100 async output rate: 1 2 4 5 10 20 25 40 50 100 200
    timeout: 1.0
    reconnect_period: 0.2
    startup_grace: 10.0
    warn_hold: 5.0
    hardware_id: imu
    frame_id: imu_link
    autostart: true
    orientation_stddev: 0.01          # rad
    angular_velocity_stddev: 0.001    # rad/s
    linear_acceleration_stddev: 0.01  # m/s^2

hull_driver:
  ros__parameters:
    port: runs/devices/hull
    baudrate: 115200
    rate_hz: 2.0                # streaming rate set on the board, 0..10 Hz
    timeout: 2.0
    reconnect_period: 0.2
    startup_grace: 10.0
    warn_hold: 5.0
    hardware_id: hull
    frame_id: hull_link
    autostart: true
    pressure_stddev: 50.0       # Pa
    temperature_stddev: 0.5     # degC
    humidity_stddev: 0.03       # 0..1

wing_driver:
  ros__parameters:
    port: runs/devices/wing
    baudrate: 57600
    rate_hz: 20.0               # state polls per second (wing/state rate)
    timeout: 1.0
    reconnect_period: 0.2
    startup_grace: 10.0
    warn_hold: 5.0
    hardware_id: wing
    frame_id: wing_link
    autostart: true
    servo_id: 1
    min_angle: -1.5707963267948966   # rad, -90 deg
    max_angle: 1.5707963267948966    # rad, +90 deg
    angle_offset: 0.0                # rad, servo shaft angle at alpha_w = 0
    default_rate: 1.0                # rad/s when a command has max_rate 0
    recover_on_command: true
    publish_joint_state: true        # also joint_states (sensor_msgs/JointState, wing_joint)
    deadman_timeout: 5.0             # s without a command while the supervisor is armed: safe state
    supervisor_node: safety          # the only node whose commands execute while it is armed

ballast_driver:
  ros__parameters:
    port: runs/devices/ballast
    baudrate: 115200
    rate_hz: 5.0                # streaming rate set on the controller, 0..20 Hz
    timeout: 1.0
    reconnect_period: 0.2
    startup_grace: 10.0
    warn_hold: 5.0
    hardware_id: ballast
    frame_id: ballast_link
    autostart: true
    min_volume: -0.0005         # m^3 (-500 mL), narrowed by the controller's limits
    max_volume: 0.0005          # m^3 (+500 mL)
    recover_on_command: true
    deadman_timeout: 5.0             # s without a command while the supervisor is armed: safe state
    supervisor_node: safety          # the only node whose commands execute while it is armed
