silhouette_test(detect_test
  SOURCES segmenter_test.cc segmenter_real_scan_test.cc candidate_generator_test.cc
          example_labeller_test.cc detector_test.cc ../testing/scan_fixtures.cc
  DEPS silhouette_detect silhouette_floor_evaluation)
