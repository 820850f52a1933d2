# Command-line tools beside the service. silhouette-sim: generated scans.
find_package(CLI11 CONFIG REQUIRED)
# The virtual scanner on CAD meshes: Embree 3 (Debian libembree-dev ships embree-config,
# target `embree`) and tinyobjloader (libtinyobjloader-dev, float build).
find_package(embree 3 CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
silhouette_library(silhouette_mesh_sim
  SOURCES sim/triangle_mesh.cc sim/mesh_catalog.cc sim/embree_geometry.cc sim/mesh_scenes.cc
          sim/scan_labels.cc sim/mesh_extent.cc sim/stereo_renderer.cc sim/stereo_conditions.cc
          sim/stereo_scenes.cc
  DEPS silhouette_synth silhouette_stereo_calibration silhouette_stereo_colour embree
       tinyobjloader::tinyobjloader)
add_executable(silhouette-sim sim/sim_main.cc sim/scene_command.cc sim/stereo_command.cc)
target_include_directories(silhouette-sim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette-sim PRIVATE silhouette_mesh_sim CLI11::CLI11 opencv_imgcodecs)
target_compile_definitions(silhouette-sim PRIVATE
    SILHOUETTE_DEFAULT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# silhouette-eval: evaluations on public data sets. The pieces are a library so the
# tests can call them; the executable only adds the command line.
find_package(GIF REQUIRED)
silhouette_library(silhouette_eval
  SOURCES eval/gif_image.cc eval/mpeg7_dataset.cc eval/shape_retrieval.cc
          eval/svm_cross_validation.cc eval/shapes_evaluation.cc
          eval/real_scan_segmentation.cc eval/report_output.cc
  DEPS silhouette_descriptors silhouette_shape_context silhouette_contours silhouette_detect
       opencv_ml ${GIF_LIBRARIES})
target_include_directories(silhouette_eval PRIVATE ${GIF_INCLUDE_DIRS})
add_executable(silhouette-eval eval/eval_main.cc eval/shapes_command.cc eval/segment_command.cc)
target_include_directories(silhouette-eval PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette-eval PRIVATE silhouette_eval CLI11::CLI11)

# silhouette-eval range: generated mesh scans (sim/) through the library's range pipeline.
silhouette_library(silhouette_eval_range
  SOURCES eval/range_splits.cc eval/range_protocol.cc eval/range_dataset.cc
          eval/range_examples.cc eval/range_detection.cc
          eval/range_evaluation.cc eval/range_markdown.cc eval/roc_plot.cc
          eval/floor_evaluation.cc
  DEPS silhouette_mesh_sim silhouette_detect silhouette_floor_evaluation opencv_imgproc
       opencv_imgcodecs)
target_sources(silhouette-eval PRIVATE eval/range_command.cc eval/range_scans_command.cc)
target_link_libraries(silhouette-eval PRIVATE silhouette_eval_range)
target_compile_definitions(silhouette-eval PRIVATE
    SILHOUETTE_DEFAULT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# silhouette-eval stereo: rendered stereo pairs (sim/) and the Middlebury pairs through
# the library's stereo pipeline.
silhouette_library(silhouette_eval_stereo
  SOURCES eval/stereo_truth.cc eval/stereo_middlebury.cc eval/stereo_evaluation.cc
          eval/stereo_fused_fit.cc eval/stereo_losses.cc
  DEPS silhouette_eval_range silhouette_mesh_sim silhouette_stereo_recognise
       silhouette_shape_context opencv_imgproc opencv_imgcodecs)
target_sources(silhouette-eval PRIVATE eval/stereo_command.cc)
target_link_libraries(silhouette-eval PRIVATE silhouette_eval_stereo)

# Annotated boxes of real lidar sweeps (Argoverse 2 json) and the points inside them:
# ground truth for evaluations on real sweeps. Debian's nlohmann-json3-dev reads the json.
find_package(nlohmann_json 3 CONFIG REQUIRED)
silhouette_library(silhouette_eval_cuboids
  SOURCES eval/cuboid_points.cc
  DEPS silhouette_core Eigen3::Eigen nlohmann_json::nlohmann_json)
