# silhouette_node and bag reading against a real roscore (Debian's ros-core: roscore,
# rosbag record). The ROS side is C++17 (client/ros/CMakeLists.txt); what it publishes is
# made by the library in a C++20 part.
add_library(ros_test_support STATIC ros_test_fixtures.cc ../e2e/server_process.cc
  ../testing/child_process.cc ../testing/built_binary.cc ../testing/stereo_fixtures.cc)
target_include_directories(ros_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ros_test_support PUBLIC silhouette_proto_convert silhouette_scan
  opencv_imgproc opencv_imgcodecs)
target_compile_definitions(ros_test_support PRIVATE SILHOUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SILHOUETTE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# roscore, silhouette_node, clouds and a topic's collector (the test and bench/).
add_library(ros_harness STATIC ros_harness.cc)
target_include_directories(ros_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ros_harness PUBLIC ros_test_support silhouette_msgs)
target_compile_definitions(ros_harness PRIVATE SILHOUETTE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
set_target_properties(ros_harness PROPERTIES CXX_STANDARD 17)

find_package(nlohmann_json 3 CONFIG REQUIRED)
silhouette_test(ros_node_test
  SOURCES ros_node_test.cc
  DEPS ros_harness nlohmann_json::nlohmann_json)
set_target_properties(ros_node_test PROPERTIES CXX_STANDARD 17)
add_dependencies(ros_node_test silhouette-server silhouette silhouette_node)

silhouette_test(ros_wire_test
  SOURCES ros_wire_test.cc
  DEPS silhouette_ros_node silhouette_stereo_calibration)
set_target_properties(ros_wire_test PROPERTIES CXX_STANDARD 17)
