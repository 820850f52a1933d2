# tests for tools/eval (silhouette-eval)
silhouette_test(eval_test
  SOURCES gif_image_test.cc mpeg7_dataset_test.cc shape_retrieval_test.cc
          svm_cross_validation_test.cc real_scan_segmentation_test.cc report_output_test.cc
  DEPS silhouette_eval silhouette_synth opencv_imgproc)
# Runs the built binary (SILHOUETTE_BIN_DIR) on three MPEG-7 classes.
silhouette_test(eval_shapes_command_test
  SOURCES shapes_command_test.cc ../../testing/built_binary.cc ../../testing/markdown_table.cc
  DEPS silhouette_core)
add_dependencies(eval_shapes_command_test silhouette-eval)
# silhouette-eval range: its numeric pieces and the floor section, then the binary on a
# handful of small scans.
silhouette_test(eval_range_test
  SOURCES range_test.cc range_splits_test.cc range_lidar_test.cc floor_evaluation_test.cc
  DEPS silhouette_eval_range opencv_imgproc)
silhouette_test(eval_range_command_test
  SOURCES range_command_test.cc ../../testing/built_binary.cc ../../testing/markdown_table.cc
  DEPS silhouette_scan)
add_dependencies(eval_range_command_test silhouette-eval)
# silhouette-eval segment on a fixture scan: the table, and a failed --output write.
silhouette_test(eval_segment_command_test
  SOURCES segment_command_test.cc ../../testing/built_binary.cc ../../testing/markdown_table.cc
          ../../testing/scan_fixtures.cc
  DEPS silhouette_scan)
add_dependencies(eval_segment_command_test silhouette-eval)
# Points inside the annotated boxes of the real Argoverse 2 sweeps.
silhouette_test(eval_cuboid_test
  SOURCES cuboid_points_test.cc
  DEPS silhouette_eval_cuboids silhouette_scan)
# silhouette-eval stereo's own code: the fit, the scale truth, a tiny run.
silhouette_test(eval_stereo_test
  SOURCES stereo_evaluation_test.cc
  DEPS silhouette_eval_stereo opencv_imgproc)
