// The 3D-scale measurement of the stereo pipeline (Byeon 2010 sec. 3.3) checked on
// real rectified pairs with ground-truth disparity: the Middlebury 2001/2003 scenes of
// shared/data/stereo_middlebury_2001_2003. Objects are taken from the ground truth:
// regions of smoothly varying disparity (neighbours within `join_disparity_px`) that do
// not touch the image border. Each object's colour descriptor is learned from its
// ground-truth mask in the left image (ColourClusterer), then the pair is measured as at
// recognition (StereoMeasurer: colour segmentation of both views, curve features,
// matching, D), and again from the ground-truth masks of both views, which separates
// the segmentation's error from that of the features and the matching. The truth is the same
// matched left features triangulated with the ground-truth disparity (what D should have been), and
// the object's full extent from its ground-truth outline. The scenes ship no calibration: a nominal
// one is used for both sides of the comparison, and the relative error does not depend on the
// baseline. Not thread-safe in itself.
#pragma once

#include <string>
#include <vector>

#include "silhouette/core/result.h"

namespace silhouette::eval {

struct MiddleburyOptions {
  std::string data_dir;  // the shared data folder (holds stereo_middlebury_2001_2003/)
  // Nominal rig: focal length in px (0: the image width, a ~53 deg field of view) and
  // baseline. Both sides of the comparison use them.
  double fx = 0;
  double baseline_m = 0.16;
  // Ground-truth region growing: neighbours whose disparities differ by at most this
  // (px) belong to one surface.
  double join_disparity_px = 1.0;
  // Objects smaller than this share of the image are skipped; at most this many per
  // scene, largest first.
  double min_object_fraction = 0.01;
  int max_objects_per_scene = 3;
  Status Validate() const;
};

struct MiddleburyObject {
  std::string scene;
  int index = 0;   // per scene, largest first
  int pixels = 0;  // of its ground-truth mask
  double mean_disparity = 0;
  bool measured = false;
  std::string why_not;  // when not measured: the stage's message
  int matches = 0;
  double scale_m = 0;        // D measured
  double truth_scale_m = 0;  // the same matched features with ground-truth disparity
  double extent_m = 0;       // the ground-truth outline's largest 3D distance
  double error_percent = 0;  // |scale - truth| / truth * 100
  // The same measurement from the ground-truth masks (left: the object's; right: it
  // warped by the ground-truth disparity) instead of colour segmentation: what curve
  // features, matching and triangulation give when the segmentation is right.
  bool mask_measured = false;
  std::string mask_why_not;
  int mask_matches = 0;
  double mask_scale_m = 0, mask_truth_scale_m = 0, mask_error_percent = 0;
  // The silhouette scale (SilhouetteScale) of the colour segmentation, against the same
  // silhouette edges at the ground-truth disparity (TruthSilhouetteScale).
  bool silhouette_measured = false;
  double silhouette_scale_m = 0, truth_silhouette_scale_m = 0, silhouette_error_percent = 0;
};

// NotFound when the folder is missing; errors of reading the images.
Result<std::vector<MiddleburyObject>> RunMiddleburyScale(const MiddleburyOptions& options);

std::string FormatMiddleburyMarkdown(const std::vector<MiddleburyObject>& objects,
                                     const MiddleburyOptions& options);

}  // namespace silhouette::eval
