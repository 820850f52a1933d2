silhouette_test(range_image_test
  SOURCES range_image_test.cc range_image_renderer_test.cc sensor_resolution_test.cc ../testing/scan_fixtures.cc
  DEPS silhouette_range_image opencv_imgproc)
