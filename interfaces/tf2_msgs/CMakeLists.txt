# tf2_msgs as ROS 2 (ros2/geometry2, Jazzy) defines it, for the pip environment, whose
# wheels do not carry it: the messages of /tf and /tf_static, built by the same rosidl
# pipeline as msgs/, so the type and its RIHS01 hash are the real ones (test/test_shape.py
# checks the hash against rosbags' Jazzy store). On a full ROS 2 install the system
# tf2_msgs is used instead (interfaces/COLCON_IGNORE keeps colcon away from this copy).
# The services (FrameGraph, LookupTransform) are not built: nothing here serves them.
cmake_minimum_required(VERSION 3.16)
project(tf2_msgs NONE)
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../msgs/cmake/lab_fix_imported_includes.cmake)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
_lab_fix_imported_includes()
