<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>buoy_bringup</name>
  <version>0.1.0</version>
  <description>Node graphs, launch files, configuration and the buoy command-line tool.</description>
  <maintainer email="buoy-dev@example.com">Buoy developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_aggregator</exec_depend>  <!-- started by launch/graph.launch.py -->
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <!-- optional at run time: without it the frames node publishes no /tf_static (the PyPI
       wheels lack it; rosdep installs it on a system Jazzy) -->
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>buoy_msgs</exec_depend>
  <exec_depend>buoy_runtime</exec_depend>
  <exec_depend>buoy_sim</exec_depend>
  <exec_depend>buoy_drivers</exec_depend>
  <exec_depend>buoy_control</exec_depend>
  <exec_depend>buoy_log</exec_depend>
  <exec_depend>buoy_model</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
