# tests for classify
silhouette_test(classify_test
  SOURCES roc_test.cc cv_folds_test.cc svm_classifier_test.cc class_trainer_test.cc combination_test.cc
          combined_calibration_test.cc
  DEPS silhouette_classify opencv_imgproc opencv_imgcodecs)
