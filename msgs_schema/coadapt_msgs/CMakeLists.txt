cmake_minimum_required(VERSION 3.8)
project(coadapt_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Perturbation.msg"
  "msg/PerturbationEvent.msg"
  "msg/Collision.msg"
  "msg/MarkerDetection.msg"
  "msg/MarkerDetectionArray.msg"
  "msg/Heartbeat.msg"
  "msg/Edge.msg"
  "msg/LightingStatus.msg"
  "msg/Observation.msg"
  "msg/Instruction.msg"
  "msg/ExecutionStatus.msg"
  "msg/MissionStatus.msg"
  "msg/AdaptationEvent.msg"
  "srv/InjectPerturbation.srv"
  "srv/PlanMission.srv"
  "action/ExecuteInstructions.action"
  "action/GoToWaypoint.action"
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
