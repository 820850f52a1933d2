# benchmarks

add_executable(floor_bench floor_bench.cc)
target_link_libraries(floor_bench PRIVATE silhouette_floor silhouette_floor_evaluation silhouette_synth
  benchmark::benchmark)
# The SemanticKITTI scan, read in place.
target_compile_definitions(floor_bench PRIVATE
                           SILHOUETTE_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

if(SILHOUETTE_BUILD_SERVICE)
  find_package(CLI11 CONFIG REQUIRED)
  # The classes both load programs set up from generated scans.
  add_library(silhouette_load_setup STATIC load_setup.cc)
  target_include_directories(silhouette_load_setup PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(silhouette_load_setup PUBLIC silhouette_proto_convert silhouette_synth)
  add_executable(silhouette-load load_client.cc)
  target_include_directories(silhouette-load PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(silhouette-load PRIVATE silhouette_load_setup silhouette_scan CLI11::CLI11)
  # The soak benchmark (not in CI): starts silhouette-server itself, mixed load
  # for 10 minutes. Its stereo pairs are the tests' drawn ones.
  add_executable(silhouette-soak soak.cc ${PROJECT_SOURCE_DIR}/tests/testing/stereo_fixtures.cc
               ${PROJECT_SOURCE_DIR}/tests/testing/child_process.cc)
  target_include_directories(silhouette-soak PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(silhouette-soak PRIVATE silhouette_load_setup CLI11::CLI11)
  add_dependencies(silhouette-soak silhouette-server)
endif()

add_executable(segmentation_bench segmentation_bench.cc)
target_link_libraries(segmentation_bench PRIVATE silhouette_detect silhouette_synth benchmark::benchmark)

# Descriptor time per contour and SVM training time (descriptors/classify).
set(DESCRIPTOR_BENCH_DATA "${PROJECT_SOURCE_DIR}/../shared/data")
add_executable(descriptor_bench descriptor_bench.cc)
target_link_libraries(descriptor_bench PRIVATE silhouette_descriptors silhouette_shape_context opencv_imgproc
                      opencv_imgcodecs benchmark::benchmark)
target_compile_definitions(descriptor_bench PRIVATE
                           SILHOUETTE_SHARED_DATA="${DESCRIPTOR_BENCH_DATA}")
add_executable(svm_train_bench svm_train_bench.cc)
target_link_libraries(svm_train_bench PRIVATE silhouette_classify opencv_imgproc
                      benchmark::benchmark)

if(SILHOUETTE_BUILD_TOOLS)
  # Needs the stereo renderer of tools/sim for its pairs.
  add_executable(stereo_recognise_bench stereo_recognise_bench.cc)
  target_link_libraries(stereo_recognise_bench PRIVATE silhouette_mesh_sim
    silhouette_stereo_recognise benchmark::benchmark)
  target_compile_definitions(stereo_recognise_bench PRIVATE
      SILHOUETTE_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  # The virtual scanner on CAD meshes (tools/sim): Embree build, scan time, points at 3 m.
  add_executable(mesh_sim_bench mesh_sim_bench.cc)
  target_link_libraries(mesh_sim_bench PRIVATE silhouette_mesh_sim benchmark::benchmark)
  target_compile_definitions(mesh_sim_bench PRIVATE
                             SILHOUETTE_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

# Stereo colour stage at 640x480 (Byeon 2010 sec. 3.1): assignment, segmentation, training.
add_executable(stereo_colour_bench stereo_colour_bench.cc)
target_link_libraries(stereo_colour_bench PRIVATE silhouette_stereo_colour opencv_imgcodecs
                      benchmark::benchmark)
target_compile_definitions(stereo_colour_bench PRIVATE
                           SILHOUETTE_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# Stereo curve features per boundary of a 640x480 object (Byeon 2010 sec. 3.2).
add_executable(stereo_curves_bench stereo_curves_bench.cc)
target_link_libraries(stereo_curves_bench PRIVATE silhouette_stereo_curves opencv_imgproc
                      benchmark::benchmark)

# Stereo matching of curve features and the 3D scale (Byeon 2010 sec. 3.2.3, 3.3).
add_executable(stereo_match_bench stereo_match_bench.cc)
target_link_libraries(stereo_match_bench PRIVATE silhouette_stereo_match silhouette_stereo_scale
                      benchmark::benchmark)
# silhouette_node's latency against RecognizeScan, and a 20 Hz publisher (starts its own
# roscore, server and node; the tests' ROS harness).
if(SILHOUETTE_ROS_BUILT AND TARGET ros_harness)
  add_executable(ros_node_latency ros_node_latency.cc)
  target_link_libraries(ros_node_latency PRIVATE ros_harness)
  set_target_properties(ros_node_latency PROPERTIES CXX_STANDARD 17)
  add_dependencies(ros_node_latency silhouette-server silhouette_node)
endif()
