# diagnostic_aggregator analyzers for the buoy's /diagnostics (ROS 2 Jazzy, a system install):
#   ros2 run diagnostic_aggregator aggregator_node --ros-args --params-file \
#     $(ros2 pkg prefix --share buoy_bringup)/config/diagnostics_aggregator.yaml
# publishes /diagnostics_agg: Buoy/Mission, Buoy/Sensors, Buoy/Actuators and Buoy/Simulation.
# Status names are the nodes' own: `mission` and `safety`, `<node>: <device>` for each driver,
# `plant` for the simulated plant (docs/architecture.md). A driver listed under `expected` that publishes nothing turns stale.
analyzers:
  ros__parameters:
    path: Buoy
    mission:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Mission
      expected: ['mission', 'safety']
      timeout: 5.0
    sensors:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Sensors
      expected: ['depth_driver: depth', 'imu_driver: imu', 'hull_driver: hull']
      startswith: ['depth_driver', 'imu_driver', 'hull_driver']
      timeout: 5.0
    actuators:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Actuators
      expected: ['wing_driver: wing', 'ballast_driver: ballast']
      startswith: ['wing_driver', 'ballast_driver']
      timeout: 5.0
    simulation:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Simulation
      startswith: ['plant']
      timeout: 5.0
