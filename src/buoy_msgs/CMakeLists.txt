cmake_minimum_required(VERSION 3.8)
project(buoy_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BallastCommand.msg"
  "msg/BallastState.msg"
  "msg/Depth.msg"
  "msg/HullStatus.msg"
  "msg/MissionEvent.msg"
  "msg/MissionState.msg"
  "msg/PlantState.msg"
  "msg/SafetyStatus.msg"
  "msg/WingCommand.msg"
  "msg/WingState.msg"
  "srv/AbortMission.srv"
  "srv/InjectFault.srv"
  "srv/StartMission.srv"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
