# The `silhouette` command-line client, and what the other C++ clients share with it.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)

# The channel (TLS, token), deadlines, error reporting and JSON output every C++ client
# uses: the CLI and silhouette_node.
add_library(silhouette_client_common STATIC client_common.cc)
target_include_directories(silhouette_client_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_client_common PUBLIC silhouette_proto silhouette_core)

# ROS 1 (Debian 12's roscpp and rosbag_storage): silhouette_node and the CLI's bag
# reading (client/ros). AUTO builds them when the packages are there; ON requires them
# (the test command), OFF leaves them out (the server's container image).
set(SILHOUETTE_WITH_ROS AUTO CACHE STRING "Build the ROS node and bag reading: AUTO, ON, OFF")
set_property(CACHE SILHOUETTE_WITH_ROS PROPERTY STRINGS AUTO ON OFF)
set(SILHOUETTE_ROS_BUILT OFF CACHE INTERNAL "silhouette_node and bag reading are built")
if(NOT SILHOUETTE_WITH_ROS STREQUAL "OFF")
  add_subdirectory(ros)
endif()
if(NOT SILHOUETTE_ROS_BUILT)
  # Without ROS, `silhouette recognize FILE.bag` says what the build lacks.
  add_library(silhouette_bag_clouds STATIC bag_clouds_unavailable.cc)
  target_include_directories(silhouette_bag_clouds PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(silhouette_bag_clouds PUBLIC silhouette_proto silhouette_core)
endif()

add_executable(silhouette client_main.cc annotate.cc stereo_commands.cc
  stereo_annotate.cc class_commands.cc store_commands.cc range_commands.cc)
target_include_directories(silhouette PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette PRIVATE silhouette_client_common silhouette_bag_clouds
  silhouette_proto_convert silhouette_scan CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc
  opencv_imgcodecs)

# The Python package (client/python): its wheel, built by the package's own PEP 517
# backend (no package index), with the stubs generated from proto/ at build time.
add_subdirectory(python)
