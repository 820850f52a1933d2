// Drawn stereo pairs for the tests of the stereo pipeline (tests/stereo), the service
// (tests/server), the wire conversion (tests/proto) and end to end (tests/e2e): a flat,
// non-textured polygon facing a rectified rig at depth z (the thesis's object, Byeon
// 2010 sec. 3), drawn into both views with the right one shifted by the disparity
// fx B / z, over the same cluttered background in both (far away: no disparity).
// Exact: the polygon's corners give the true 3D scale.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "silhouette/stereo/recognise/stereo_measurer.h"

namespace silhouette::testing {

constexpr double kRigFx = 525, kRigBaselineM = 0.12;

// fx = fy = 525, principal point (320, 240), baseline 12 cm, for 640 x 480.
StereoCalibration DrawnRig();

struct DrawnStereoScene {
  StereoPair pair;
  cv::Mat mask;           // CV_8UC1 over the left image, 255 on the object
  double true_scale = 0;  // max pairwise distance of the outline's corners, m
};

// The polygon `outline_m` (metres, centred on the optical axis, y down) at depth `z_m`
// in colour `bgr` scaled by `gain` (illumination), clutter from `seed`; the right
// view (object and clutter) moved down by `right_row_shift` px (an unrectified pair
// when nonzero).
DrawnStereoScene DrawStereoScene(const std::vector<cv::Point2d>& outline_m, double z_m,
                                 const cv::Scalar& bgr, uint64_t seed, double gain = 1.0,
                                 int right_row_shift = 0);

// A square of side `side_m`, centred.
std::vector<cv::Point2d> SquareOutline(double side_m);
// An L-shape whose largest corner distance is `diagonal_m`.
std::vector<cv::Point2d> LShapeOutline(double diagonal_m);

// `rig` as OpenCV stereoRectify writes it (YAML FileStorage: P1, P2 with P2(0,3) =
// -fx B, image_width, image_height), and as one ROS CameraInfo YAML per camera (right:
// P[3] = -fx B), the two text forms a client sends.
std::string OpenCvRigYaml(const StereoCalibration& rig);
std::string RosCameraInfoYaml(const StereoCalibration& rig, bool right_camera);

// The share of the union of two masks that both cover (0 for two empty masks).
double MaskIoU(const cv::Mat& a, const cv::Mat& b);

// A drawn pair over a textured wall at `wall_z_m` (grey, brightness in 4 px cells of
// 0.6-1.2, both views at the wall's disparity) instead of the untextured background:
// the polygon `outline_m` in `bgr` either stands before it at `object_z_m` (flat
// paint), or, with object_z_m == wall_z_m, is painted on the wall (the wall's texture in
// shades of `bgr`: a poster, no object).
DrawnStereoScene TexturedWallScene(const std::vector<cv::Point2d>& outline_m, double object_z_m,
                                   double wall_z_m, const cv::Scalar& bgr, uint64_t seed);

// A wall whose red paint varies in brightness in 4 px cells (shades of one colour, as a
// colour segmentation takes them all), kWallDisparity px further left in the right view,
// and in front of it a flat box of the same red, kBoxDisparity px further left.
constexpr int kWallDisparity = 20, kBoxDisparity = 60;
struct WallScene {
  cv::Mat left, right;
  cv::Mat left_box;  // CV_8UC1, 255 on the box in the left view
  cv::Mat region;    // the box and the wall around it, as the colours find them
};
WallScene WallAndBox();

// The object colours the tests use (BGR).
inline const cv::Scalar kDrawnRed(30, 30, 200);
inline const cv::Scalar kDrawnBlue(220, 120, 0);

}  // namespace silhouette::testing
