# The algorithm library, one target per stage along the data's path. No gRPC, no SQLite.
silhouette_library(silhouette_core
  SOURCES core/status.cc core/stage_timer.cc
  DEPS Eigen3::Eigen)

silhouette_library(silhouette_scan
  SOURCES scan/scan.cc scan/organizer.cc scan/organizer_analysis.cc scan/ring_organizer.cc scan/ring_viewpoint.cc
          scan/readers/threedtk_reader.cc scan/readers/pcd_reader.cc
          scan/readers/ply_reader.cc scan/readers/kitti_reader.cc
          scan/readers/scan_reader.cc scan/readers/scan_writer.cc
  DEPS silhouette_core ${LZF_LIBRARY})
target_include_directories(silhouette_scan PRIVATE ${LZF_INCLUDE_DIR})

silhouette_library(silhouette_floor
  SOURCES floor/floor_labeller.cc floor/floor_sweep.cc floor/floor_refinement.cc
          floor/support_plane.cc floor/wall_labeller.cc
  DEPS silhouette_scan)
# Evaluation only (tools/eval and the tests; the server does not link it): the floor
# labelling's scores and the labeller on raw, unorganized clouds the protocols compare.
silhouette_library(silhouette_floor_evaluation
  SOURCES floor/cloud_floor_labeller.cc floor/floor_metrics.cc
  DEPS silhouette_floor)

silhouette_library(silhouette_range_image
  SOURCES range_image/range_image.cc range_image/range_image_renderer.cc
          range_image/sensor_resolution.cc
  DEPS silhouette_scan opencv_core)

silhouette_library(silhouette_contours
  SOURCES contours/contour.cc contours/binariser.cc contours/depth_splitter.cc
          contours/contour_extractor.cc
          contours/contour_augmentation.cc
  DEPS silhouette_range_image opencv_core opencv_imgproc)

silhouette_library(silhouette_descriptors
  SOURCES descriptors/descriptor_kind.cc descriptors/contour_sampling.cc descriptors/eigen_css.cc
          descriptors/eigen_css_space.cc descriptors/contour_descriptors.cc
          descriptors/geometric_hu.cc descriptors/border_signature.cc
          descriptors/disk_basis.cc descriptors/zernike.cc descriptors/art.cc
  DEPS silhouette_core opencv_core opencv_imgproc PkgConfig::FFTW3)
# Evaluation only: shape context (Belongie et al. 2002), the baseline the shape and
# stereo evaluations compare the paper's descriptors with; the server does not link it.
silhouette_library(silhouette_shape_context
  SOURCES descriptors/shape_context.cc
  DEPS silhouette_descriptors opencv_shape)

silhouette_library(silhouette_classify
  SOURCES classify/roc.cc classify/cv_folds.cc classify/svm_classifier.cc classify/class_model.cc
          classify/class_trainer.cc classify/combination.cc
          classify/combined_calibration.cc
  DEPS silhouette_descriptors opencv_core opencv_ml)

silhouette_library(silhouette_detect
  SOURCES detect/segmenter.cc detect/candidate_generator.cc detect/detector.cc
          detect/example_labeller.cc
  DEPS silhouette_floor silhouette_contours silhouette_classify)

silhouette_library(silhouette_synth
  SOURCES synth/synthetic_scanner.cc synth/demo_scenes.cc
  DEPS silhouette_scan)

# The stereo pipeline (Byeon 2010), one target per stage: stereo pair -> colour ->
# curve features -> matching and 3D scale -> recognition.
# (helpers append their silhouette_library blocks here)
silhouette_library(silhouette_stereo_colour
  SOURCES stereo/colour/model_palette.cc stereo/colour/colour_image.cc
          stereo/colour/colour_clusterer.cc stereo/colour/shaded_match.cc
          stereo/colour/colour_segmenter.cc stereo/colour/image_noise.cc
  DEPS silhouette_core Eigen3::Eigen opencv_core opencv_imgproc)
silhouette_library(silhouette_stereo_calibration
  SOURCES stereo/stereo_calibration.cc
  DEPS silhouette_core Eigen3::Eigen opencv_core)
silhouette_library(silhouette_stereo_match
  SOURCES stereo/match/stereo_matcher.cc
  DEPS silhouette_stereo_calibration)
silhouette_library(silhouette_stereo_scale
  SOURCES stereo/scale/object_scale.cc stereo/scale/silhouette_scale.cc stereo/scale/marked_object_match.cc
  DEPS silhouette_core silhouette_stereo_calibration Eigen3::Eigen opencv_core)
silhouette_library(silhouette_stereo_depth
  SOURCES stereo/depth/scene_disparity.cc stereo/depth/disparity_planes.cc
          stereo/depth/background_cut.cc stereo/depth/region_relief.cc
  DEPS silhouette_core opencv_core opencv_imgproc opencv_calib3d)
silhouette_library(silhouette_stereo_curves
  SOURCES stereo/curves/curve_feature_detector.cc
  DEPS silhouette_core Eigen3::Eigen opencv_core opencv_imgproc)

silhouette_library(silhouette_stereo_recognise
  SOURCES stereo/recognise/stereo_measurer.cc stereo/recognise/stereo_example_maker.cc
          stereo/recognise/stereo_recogniser.cc
  DEPS silhouette_stereo_colour silhouette_stereo_curves silhouette_stereo_match
       silhouette_stereo_scale silhouette_stereo_depth silhouette_descriptors)

add_library(silhouette_lib INTERFACE)
target_link_libraries(silhouette_lib INTERFACE silhouette_detect silhouette_synth
                      silhouette_stereo_recognise)
