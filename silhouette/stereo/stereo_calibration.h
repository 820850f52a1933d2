// The calibration of a rectified stereo rig, and triangulation from it (Byeon 2010
// sec. 3.3; the standard rectified model: Z = fx B / d, X = (u - cx) Z / fx,
// Y = (v - cy) Z / fy with d = u_left - u_right). Accepts the two conventions robots
// ship: OpenCV's stereoRectify output (a YAML/XML FileStorage with P1, P2 or with M1
// and T) and the ROS sensor_msgs/CameraInfo pair (YAML; right P[3] = Tx = -fx B).
// Values; thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

struct StereoCalibration {
  // Left rectified camera's intrinsics, pixels.
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // Distance between the two optical centres, metres (> 0).
  double baseline_m = 0;
  // The image size it is for; 0 x 0 accepts any (images are then not checked).
  int width = 0, height = 0;

  // OK, or InvalidArgument naming the field ("calibration.fx: must be positive").
  Status Validate() const;
  // InvalidArgument when width/height are set and differ from the image's.
  Status CheckImageSize(const cv::Size& size) const;

  // The 3D point (left camera frame, m) of a left/right correspondence on rectified
  // images: d = left.x - right.x, v = the mean of the two rows (equal on a perfect
  // rectification). InvalidArgument when the calibration is invalid, a coordinate is
  // not finite or the disparity is not positive.
  Result<Eigen::Vector3d> Triangulate(const cv::Point2d& left, const cv::Point2d& right) const;
};

// OpenCV FileStorage text (YAML, XML or JSON), as written by stereoRectify / the
// samples' stereo_calib (its extrinsics.yml): P1 and P2 (3x4; baseline = -P2(0,3) /
// P2(0,0)) or, unrectified, M1 and T (baseline = |T|, in T's units: metres when the
// board's square size was; an approximation, as the rectified focal length differs
// slightly from M1's). P1 and P2 must share focal length and principal point
// (CALIB_ZERO_DISPARITY, stereoRectify's default) and describe a horizontal rig with the
// right camera on the right. Optional image_width / image_height. InvalidArgument
// naming the missing or bad node ("calibration.P2(0,3): ...").
Result<StereoCalibration> ParseOpenCvStereoCalibration(const std::string& text);

// Two ROS CameraInfo messages in YAML (camera_calibration's output: image_width,
// image_height, projection_matrix: {rows: 3, cols: 4, data: [...]}), left then right;
// also message dumps (width, height, P or p: 12 numbers). The "%YAML" directive is
// optional. fx, fy, cx, cy from the left P; baseline = -(P_right[3] - P_left[3]) / fx;
// the same checks as above. InvalidArgument naming the file and field
// ("right.projection_matrix: ...").
Result<StereoCalibration> ParseRosCameraInfoPair(const std::string& left_yaml,
                                                 const std::string& right_yaml);

}  // namespace silhouette
