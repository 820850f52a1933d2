# silhouette_node and the CLI's bag reading, on Debian 12's ROS 1 packages (roscpp
# 1.15, rosbag_storage, message_filters; sensor_msgs, visualization_msgs). The ROS 1
# message headers do not compile as C++20 (they use std::allocator<void>::rebind), so
# every target here that includes one is built as C++17; they reach the rest of the
# tree through plain headers (client/bag_clouds.h) or the wire types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp message_filters)
find_library(ROSBAG_STORAGE_LIBRARY NAMES rosbag_storage)
find_library(ROSLZ4_LIBRARY NAMES roslz4)
find_path(ROSBAG_INCLUDE_DIR NAMES rosbag/bag.h)
find_path(SENSOR_MSGS_INCLUDE_DIR NAMES sensor_msgs/PointCloud2.h)
find_path(VISUALIZATION_MSGS_INCLUDE_DIR NAMES visualization_msgs/MarkerArray.h)
# gencpp generates our messages; it reads the definitions of the ones they embed.
find_file(GENCPP_SCRIPT NAMES gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(STD_MSGS_DEFINITIONS NAMES Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
find_path(GEOMETRY_MSGS_DEFINITIONS NAMES Pose.msg PATHS /usr/share/geometry_msgs/msg
          NO_DEFAULT_PATH)
find_program(ROS_PYTHON3 NAMES python3 HINTS /usr/bin)
set(missing)
foreach(v ROSCPP_FOUND ROSBAG_STORAGE_LIBRARY ROSLZ4_LIBRARY ROSBAG_INCLUDE_DIR
          SENSOR_MSGS_INCLUDE_DIR VISUALIZATION_MSGS_INCLUDE_DIR GENCPP_SCRIPT
          STD_MSGS_DEFINITIONS GEOMETRY_MSGS_DEFINITIONS ROS_PYTHON3)
  if(NOT ${v})
    list(APPEND missing ${v})
  endif()
endforeach()
if(missing)
  if(SILHOUETTE_WITH_ROS STREQUAL "ON")
    message(FATAL_ERROR "SILHOUETTE_WITH_ROS=ON but not found: ${missing} "
                        "(scripts/install-deps.sh --test installs the ROS packages)")
  endif()
  message(STATUS "ROS 1 not found (${missing}): no silhouette_node, no bag reading")
  return()
endif()
set(SILHOUETTE_ROS_BUILT ON CACHE INTERNAL "silhouette_node and bag reading are built")

# silhouette_msgs: Detection3DArray and the rest, shaped like vision_msgs (which Debian
# does not package), generated at build time.
set(MSG_NAMES ObjectHypothesis BoundingBox3D Detection3D Detection3DArray NodeStats)
set(MSG_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(MSG_FILES)
set(MSG_HEADERS)
foreach(name ${MSG_NAMES})
  list(APPEND MSG_FILES ${CMAKE_CURRENT_SOURCE_DIR}/msg/${name}.msg)
endforeach()
foreach(name ${MSG_NAMES})
  set(header ${MSG_GEN_DIR}/silhouette_msgs/${name}.h)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${ROS_PYTHON3} ${GENCPP_SCRIPT} ${CMAKE_CURRENT_SOURCE_DIR}/msg/${name}.msg
      -Isilhouette_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg -Istd_msgs:${STD_MSGS_DEFINITIONS}
      -Igeometry_msgs:${GEOMETRY_MSGS_DEFINITIONS} -p silhouette_msgs
      -o ${MSG_GEN_DIR}/silhouette_msgs -e /usr/share/gencpp
    DEPENDS ${MSG_FILES}
    COMMENT "gencpp silhouette_msgs/${name}")
  list(APPEND MSG_HEADERS ${header})
endforeach()
add_custom_target(silhouette_msgs_gen DEPENDS ${MSG_HEADERS})
add_library(silhouette_msgs INTERFACE)
target_include_directories(silhouette_msgs SYSTEM INTERFACE ${MSG_GEN_DIR})
add_dependencies(silhouette_msgs silhouette_msgs_gen)
target_link_libraries(silhouette_msgs INTERFACE PkgConfig::ROSCPP)

# ros_wire: PointCloud2, Image and CameraInfo as the wire types (the node, the CLI).
add_library(silhouette_ros_wire STATIC ros_wire.cc)
target_include_directories(silhouette_ros_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_ros_wire PUBLIC silhouette_proto PkgConfig::ROSCPP)
set_target_properties(silhouette_ros_wire PROPERTIES CXX_STANDARD 17)

# The CLI's bag reading. Debian's rosbag_storage headers include ROS 2's pluginlib and
# class_loader (their include folders are one level down) and what those include.
add_library(silhouette_bag_clouds STATIC bag_clouds.cc)
target_include_directories(silhouette_bag_clouds PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(silhouette_bag_clouds SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIR}/pluginlib
  ${ROSBAG_INCLUDE_DIR}/class_loader ${ROSBAG_INCLUDE_DIR}/rcpputils
  ${ROSBAG_INCLUDE_DIR}/rcutils ${ROSBAG_INCLUDE_DIR}/ament_index_cpp)
target_link_libraries(silhouette_bag_clouds PUBLIC silhouette_core silhouette_proto
  PRIVATE silhouette_ros_wire ${ROSBAG_STORAGE_LIBRARY} ${ROSLZ4_LIBRARY} PkgConfig::ROSCPP)
set_target_properties(silhouette_bag_clouds PROPERTIES CXX_STANDARD 17)

# The node: subscriptions, bounded queues, calls, detections and markers.
add_library(silhouette_ros_node STATIC silhouette_node.cc detection_messages.cc)
target_include_directories(silhouette_ros_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_ros_node PUBLIC silhouette_ros_wire silhouette_msgs
  silhouette_client_common)
set_target_properties(silhouette_ros_node PROPERTIES CXX_STANDARD 17)
add_executable(silhouette_node node_main.cc)
target_link_libraries(silhouette_node PRIVATE silhouette_ros_node)
set_target_properties(silhouette_node PROPERTIES CXX_STANDARD 17)
