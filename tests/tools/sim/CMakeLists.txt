# tests for tools/sim: the virtual scanner on CAD meshes (Embree), the mesh readers and
# catalogue (shared/data, read in place), the seeded mesh scenes and `silhouette-sim scene`.
silhouette_test(mesh_sim_test
  SOURCES triangle_mesh_test.cc mesh_catalog_test.cc embree_scanner_test.cc
          mesh_scenes_test.cc ../../testing/scanner_fixtures.cc
  DEPS silhouette_mesh_sim)
# Runs the built binary (SILHOUETTE_BIN_DIR) and reads its scan, labels and table back.
silhouette_test(sim_scene_command_test
  SOURCES scene_command_test.cc ../../testing/built_binary.cc ../../testing/markdown_table.cc
  DEPS silhouette_mesh_sim)
add_dependencies(sim_scene_command_test silhouette-sim)
# The stereo renderer on generated boxes, the evaluation's scenes on the shared catalogue
# (skipped without it), and `silhouette-sim stereo` run as built.
silhouette_test(stereo_sim_test
  SOURCES stereo_renderer_test.cc stereo_scenes_test.cc
  DEPS silhouette_mesh_sim opencv_imgproc)
silhouette_test(sim_stereo_command_test
  SOURCES stereo_command_test.cc ../../testing/built_binary.cc ../../testing/markdown_table.cc
  DEPS silhouette_stereo_calibration opencv_imgcodecs)
add_dependencies(sim_stereo_command_test silhouette-sim)
# `silhouette-sim demo` run as built: the analytic demo room's scan and person indices.
silhouette_test(sim_demo_command_test
  SOURCES demo_command_test.cc ../../testing/built_binary.cc
  DEPS silhouette_scan)
add_dependencies(sim_demo_command_test silhouette-sim)
