#include "tools/eval/stereo_truth.h"

#include <algorithm>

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

double LargestDistance(const std::vector<Eigen::Vector3d>& points) {
  double best = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t j = i + 1; j < points.size(); ++j) {
      best = std::max(best, (points[i] - points[j]).norm());
    }
  }
  return best;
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
  return LargestDistance(truth);
}

}  // namespace silhouette::eval
