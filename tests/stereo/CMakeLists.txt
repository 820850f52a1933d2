# tests for stereo (Byeon 2010): one silhouette_test per stage
silhouette_test(stereo_curves_test
  SOURCES curve_features_test.cc
  DEPS silhouette_stereo_curves opencv_imgproc)
silhouette_test(stereo_colour_test
  SOURCES model_palette_test.cc shaded_match_test.cc colour_test.cc
  DEPS silhouette_stereo_colour opencv_imgproc)
silhouette_test(stereo_calibration_test
  SOURCES stereo_calibration_test.cc
  DEPS silhouette_stereo_calibration opencv_calib3d)
silhouette_test(stereo_match_test
  SOURCES stereo_matcher_test.cc
  DEPS silhouette_stereo_match silhouette_stereo_scale)
silhouette_test(stereo_scale_test
  SOURCES object_scale_test.cc silhouette_scale_test.cc marked_object_match_test.cc
          ../testing/stereo_fixtures.cc
  DEPS silhouette_stereo_scale silhouette_stereo_recognise opencv_imgproc)
silhouette_test(stereo_recognise_test
  SOURCES stereo_recogniser_test.cc ../testing/stereo_fixtures.cc
  DEPS silhouette_stereo_recognise opencv_imgproc)
silhouette_test(stereo_depth_test
  SOURCES background_cut_test.cc region_relief_test.cc ../testing/stereo_fixtures.cc
  DEPS silhouette_stereo_depth silhouette_stereo_recognise opencv_imgproc)
