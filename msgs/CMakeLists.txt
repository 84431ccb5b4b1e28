cmake_minimum_required(VERSION 3.16)
project(lab_robots_msgs NONE)
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

# the wheels' bad exported include directories (shared with interfaces/tf2_msgs)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/lab_fix_imported_includes.cmake)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/OperatingState.msg"
  "msg/StringStamped.msg"
  "msg/AnalogBlock.msg"
  "srv/SetRate.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
_lab_fix_imported_includes()
