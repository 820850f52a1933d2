# tests for synth: the analytic scanner's geometry, noise and determinism, and the demo scenes.
silhouette_test(synth_test
  SOURCES synthetic_scanner_test.cc spinning_lidar_test.cc demo_scenes_test.cc ../testing/scanner_fixtures.cc
  DEPS silhouette_synth)
