# tests for floor: the labeller's contract against a transcription of the paper's rule,
# its accuracy on synthetic scans with ground truth, and a measurement on SemanticKITTI.
silhouette_test(floor_test
  SOURCES floor_labeller_test.cc floor_labeller_synthetic_test.cc floor_labeller_kitti_test.cc
  DEPS silhouette_floor silhouette_synth)
