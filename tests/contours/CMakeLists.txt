silhouette_test(contours_test
  SOURCES binariser_test.cc contour_extractor_test.cc contour_test.cc contour_augmentation_test.cc
          depth_splitter_test.cc
  DEPS silhouette_contours opencv_imgproc)
