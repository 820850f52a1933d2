# tests for floor: the labeller's contract against a transcription of the paper's rule,
# its refinements, its accuracy on synthetic scans with ground truth, the raw-points path,
# the scoring protocol, SemanticKITTI (the target), the support plane and the walls.
silhouette_test(floor_test
  SOURCES floor_labeller_test.cc floor_labeller_synthetic_test.cc floor_labeller_kitti_test.cc
          floor_metrics_test.cc cloud_floor_labeller_test.cc
          support_plane_test.cc wall_labeller_test.cc ../testing/scan_fixtures.cc
  DEPS silhouette_floor silhouette_floor_evaluation silhouette_synth)
