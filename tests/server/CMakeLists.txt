# tests for the service core (no gRPC)
silhouette_test(service_core_test
  SOURCES service_core_test.cc ../testing/scan_fixtures.cc
  DEPS silhouette_service_core opencv_imgproc)
target_include_directories(service_core_test PRIVATE ${PROJECT_SOURCE_DIR})
# how a training scan's marking (box, indices, instances, labels, mask) becomes its points
silhouette_test(example_marking_test
  SOURCES example_marking_test.cc ../testing/scan_fixtures.cc
  DEPS silhouette_service_core)
target_include_directories(example_marking_test PRIVATE ${PROJECT_SOURCE_DIR})
silhouette_test(stereo_service_test
  SOURCES stereo_service_test.cc ../testing/stereo_fixtures.cc
  DEPS silhouette_service_core opencv_imgproc)
target_include_directories(stereo_service_test PRIVATE ${PROJECT_SOURCE_DIR})
# the front end's exposure (tokens, loopback, TLS flags)
silhouette_test(server_security_test
  SOURCES security_test.cc
  DEPS silhouette_grpc_front)
target_include_directories(server_security_test PRIVATE ${PROJECT_SOURCE_DIR})
# the front end's translation of training requests (the markings copied as sent)
silhouette_test(request_convert_test
  SOURCES request_convert_test.cc
  DEPS silhouette_grpc_front)
target_include_directories(request_convert_test PRIVATE ${PROJECT_SOURCE_DIR})
