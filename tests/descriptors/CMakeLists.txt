# tests for descriptors
silhouette_test(descriptors_test
  SOURCES eigen_css_test.cc eigen_css_space_test.cc descriptor_kind_test.cc
  DEPS silhouette_descriptors opencv_imgproc opencv_imgcodecs)
