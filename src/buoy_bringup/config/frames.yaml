# The vehicle's frames: where each device is mounted on the hull (the mechanical
# description, read by the frames node of every graph and published once on /tf_static).
# Not a ROS parameters file: the frames node's `frames_file` parameter names it.
#
# base_link is the sphere's geometric centre, REP 103 FLU: x forward, y left, z up. For each
# frame: `parent` (base_link or another frame of this file), `xyz` its origin in the parent
# (m) and `rpy` its orientation in the parent (rad; fixed axes: roll about x, then pitch
# about y, then yaw about z, as URDF and static_transform_publisher; default all 0). The
# names are the drivers' `frame_id` (buoy_drivers/config/drivers.yaml). wing_link is not
# here: it turns with the wing (the wing driver's joint `wing_joint` on `joint_states`).
frames:
  pressure_link:              # Keller pressure port, bottom of the hull
    parent: base_link
    xyz: [0.0, 0.0, -0.175]   # the dynamics model's sensors.pressure_port_x/z (z down there)
  imu_link:                   # VN-100
    parent: base_link
    xyz: [0.0, 0.0, 0.05]
  hull_link:                  # hull-status board (pressure, temperature, humidity, leak)
    parent: base_link
    xyz: [0.0, 0.0, 0.10]
  ballast_link:               # ballast tank
    parent: base_link
    xyz: [0.0, 0.0, -0.05]
