// Ground truth for the stereo pipeline's 3D scale (Byeon 2010 sec. 3.3): what D would
// be if every matched feature had its true disparity. Shared by the Middlebury check and
// the rendered-pair evaluation. Pure functions: thread-safe.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/stereo/stereo_calibration.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette::eval {

// The largest true disparity within `radius` px of p (0 when none): a feature sits on
// the object's outline, and the pixel may fall just outside it, on the background or
// where the truth is unknown (0).
double TruthDisparityNear(const cv::Mat1f& disparity, const cv::Point2d& p, int radius = 2);

// The rectified model's 3D point of left pixel (u, v) at disparity d > 0.
Eigen::Vector3d TriangulateDisparity(const StereoCalibration& c, double u, double v, double d);

// D of the matched features with true disparities: the left feature of each match
// triangulated at TruthDisparityNear. Matches without a truth are skipped.
double TruthScaleOfMatches(const std::vector<StereoMatch>& matches,
                           const std::vector<CurveFeature>& left_features,
                           const cv::Mat1f& disparity, const StereoCalibration& calibration);

// The silhouette scale (SilhouetteScale) with true disparities: each row's leftmost and
// rightmost pixel of `left_mask` triangulated at the true disparity of the nearest
// pixel of the object's true mask `truth_mask` within 2 px (the segmented edge may lie
// a pixel outside the object, and a plain neighbourhood search would take an
// occluder's disparity), the largest distance between two of them. Rows whose edge has
// no object pixel near are skipped.
double TruthSilhouetteScale(const cv::Mat& left_mask, const cv::Mat& truth_mask,
                            const cv::Mat1f& disparity, const StereoCalibration& calibration);

// The renderer's truth of an object's 3D scale: the largest distance between two of its
// visible 3D points, every pixel of `mask` (CV_8UC1, the object's true left mask) with
// a true disparity, triangulated. Pixels are taken on a grid of the stride that keeps
// at most `max_points` of them, plus every pixel of the mask's outline (where the
// farthest pair lies when the object does not face the camera with a concave front).
// 0 when no pixel has a disparity.
double VisibleExtent(const cv::Mat& mask, const cv::Mat1f& disparity,
                     const StereoCalibration& calibration, int max_points = 2500);

}  // namespace silhouette::eval
