# Parameters of the plant node (buoy_sim): a ROS 2 parameters file, for --params-file,
# `ros2 param dump /plant` and the graphs. SI units, angles in radians. Every key, its
# range and its meaning are listed in the buoy_sim README; a user file passed after this one
# (or to `sweep --params`) overrides key by key and names only the keys to change.
plant:
  ros__parameters:
    # --- the node: simulation time and publication
    speed: 1.0                  # simulation seconds per wall second (1 = real time)
    step_rate: 100.0            # Hz of simulation time: fixed step dt = 1 / step_rate
    publish_rate: 20.0          # Hz of simulation time: plant/state, plant/odometry, /tf
    clock_rate: 200.0           # Hz of wall time: most /clock messages a second
    clock_period: 0.05          # s of simulation time: longest gap between two /clock messages
    max_lag: 0.1                # s of wall time the loop may fall behind before it gives steps up
    hil: false                  # true: fly wing/state and ballast/state of real actuators
    initial_depth: 0.175        # m, depth of the hull centre at start and on reset
    device_dir: runs/devices    # directory of the emulated devices' pty links
    seed: 0                     # seed of the emulators' noise
    # The dynamics model's sections (vehicle, wing, hydrodynamics, environment, actuators,
    # sensors) default to buoy_model/config/model.yaml; name here only the keys to change.
