# tests for the translation between wire messages and library types
silhouette_test(proto_stereo_convert_test
  SOURCES stereo_convert_test.cc ../testing/stereo_fixtures.cc
  DEPS silhouette_proto_convert opencv_imgproc opencv_imgcodecs)
target_include_directories(proto_stereo_convert_test PRIVATE ${PROJECT_SOURCE_DIR})
# ... and the same clouds marking training examples (server/grpc/request_convert.h)
silhouette_test(proto_convert_ring_test
  SOURCES convert_ring_test.cc
  DEPS silhouette_proto_convert silhouette_grpc_front)
target_include_directories(proto_convert_ring_test PRIVATE ${PROJECT_SOURCE_DIR})
# ... organized clouds, poses, images and options
silhouette_test(proto_convert_test
  SOURCES convert_test.cc
  DEPS silhouette_proto_convert)
target_include_directories(proto_convert_test PRIVATE ${PROJECT_SOURCE_DIR})
