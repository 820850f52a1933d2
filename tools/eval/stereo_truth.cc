#include "tools/eval/stereo_truth.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "silhouette/stereo/scale/object_scale.h"

namespace silhouette::eval {

double TruthDisparityNear(const cv::Mat1f& disparity, const cv::Point2d& p, int radius) {
  double best = 0;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = cvRound(p.x) + dx, y = cvRound(p.y) + dy;
      if (x < 0 || y < 0 || x >= disparity.cols || y >= disparity.rows) continue;
      best = std::max(best, static_cast<double>(disparity(y, x)));
    }
  }
  return best;
}

Eigen::Vector3d TriangulateDisparity(const StereoCalibration& c, double u, double v, double d) {
  const double z = c.fx * c.baseline_m / d;
  return {(u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z};
}

double TruthScaleOfMatches(const std::vector<StereoMatch>& matches,
                           const std::vector<CurveFeature>& left_features,
                           const cv::Mat1f& disparity, const StereoCalibration& calibration) {
  std::vector<Eigen::Vector3d> truth;
  for (const StereoMatch& m : matches) {
    const cv::Point2d p = left_features[m.left].point;
    const double d = TruthDisparityNear(disparity, p);
    if (d > 0) truth.push_back(TriangulateDisparity(calibration, p.x, p.y, d));
  }
  return FarthestPair(truth).distance;
}

double TruthSilhouetteScale(const cv::Mat& left_mask, const cv::Mat& truth_mask,
                            const cv::Mat1f& disparity, const StereoCalibration& calibration) {
  constexpr int kRadius = 2;
  std::vector<Eigen::Vector3d> truth;
  for (int y = 0; y < left_mask.rows; ++y) {
    const uint8_t* row = left_mask.ptr<uint8_t>(y);
    int first = -1, last = -1;
    for (int x = 0; x < left_mask.cols; ++x) {
      if (row[x] == 0) continue;
      if (first < 0) first = x;
      last = x;
    }
    if (first < 0) continue;
    for (int x : {first, last}) {
      double d = 0;
      int best = kRadius * kRadius * 2 + 1;
      for (int dy = -kRadius; dy <= kRadius; ++dy) {
        for (int dx = -kRadius; dx <= kRadius; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= truth_mask.cols || v >= truth_mask.rows) continue;
          if (truth_mask.at<uint8_t>(v, u) == 0 || dx * dx + dy * dy >= best) continue;
          best = dx * dx + dy * dy;
          d = disparity(v, u);
        }
      }
      if (d > 0) truth.push_back(TriangulateDisparity(calibration, x, y, d));
    }
  }
  return FarthestPair(truth).distance;
}

double VisibleExtent(const cv::Mat& mask, const cv::Mat1f& disparity,
                     const StereoCalibration& calibration, int max_points) {
  const int pixels = cv::countNonZero(mask);
  if (pixels == 0) return 0;
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(pixels) /
                                                                      std::max(1, max_points)))));
  std::vector<Eigen::Vector3d> points;
  auto add = [&](int u, int v) {
    const float d = disparity(v, u);
    if (d > 0) points.push_back(TriangulateDisparity(calibration, u, v, d));
  };
  for (int v = 0; v < mask.rows; v += stride) {
    for (int u = 0; u < mask.cols; u += stride) {
      if (mask.at<uint8_t>(v, u) != 0) add(u, v);
    }
  }
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask.clone(), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const std::vector<cv::Point>& outline : outlines) {
    for (const cv::Point& p : outline) add(p.x, p.y);
  }
  return FarthestPair(points).distance;
}

}  // namespace silhouette::eval
