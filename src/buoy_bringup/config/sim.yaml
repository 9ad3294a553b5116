# What the `sim` graph sets beyond each package's own parameter files (applied after them).
# A ROS 2 parameters file: `ros2 run ... --ros-args --params-file` takes it as well.
plant:
  ros__parameters:
    speed: 1.0                  # simulation s per wall s; `./buoy demo --speed F` overrides it
    hil: false                  # the emulators are the servo and the pump
recorder:
  ros__parameters:
    exclude: ^/clock$           # the bag's log times are the clock; `./buoy play --clock` rebuilds it
