#include "server/core/warm_up.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace silhouette {
namespace {

// Distance along unit `dir` from the origin to the axis-aligned box [lo, hi], or
// infinity when the ray misses it (the slab method).
double HitBox(const Eigen::Vector3d& dir, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double near = 0, far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (lo[a] > 0 || hi[a] < 0) return far;
      continue;
    }
    double t0 = lo[a] / dir[a], t1 = hi[a] / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    near = std::max(near, t0);
    far = std::min(far, t1);
    if (near > far) return std::numeric_limits<double>::infinity();
  }
  return near;
}

}  // namespace

Scan WarmUpScan() {
  constexpr int kCols = 180, kRows = 90;
  constexpr double kSensorHeight = 1.0, kMaxRange = 10.0;
  const Eigen::Vector3d box_lo(2.8, -0.25, -kSensorHeight), box_hi(3.2, 0.25, 0.7);
  Scan scan;
  scan.width = kCols;
  scan.height = kRows;
  scan.points.assign(kCols * kRows, Eigen::Vector3f::Constant(std::nanf("")));
  scan.valid.assign(kCols * kRows, 0);
  for (int r = 0; r < kRows; ++r) {
    // Row 0 looks highest.
    const double elevation = (30.0 - 60.0 * r / (kRows - 1)) * M_PI / 180;
    for (int c = 0; c < kCols; ++c) {
      const double azimuth = (45.0 - 90.0 * c / (kCols - 1)) * M_PI / 180;
      const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                                std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      double t = HitBox(dir, box_lo, box_hi);
      if (dir.z() < 0) t = std::min(t, kSensorHeight / -dir.z());  // the floor
      if (!(t <= kMaxRange)) continue;
      const int i = scan.Index(r, c);
      scan.points[i] = (t * dir).cast<float>();
      scan.valid[i] = 1;
    }
  }
  scan.pose.position = Eigen::Vector3d(0, 0, kSensorHeight);
  return scan;
}

StereoPair WarmUpPair() {
  StereoPair pair;
  pair.calibration.fx = pair.calibration.fy = 300;
  pair.calibration.cx = 160;
  pair.calibration.cy = 120;
  pair.calibration.baseline_m = 0.12;
  pair.calibration.width = 320;
  pair.calibration.height = 240;
  const cv::Scalar wall(128, 128, 128), top(40, 40, 200), bottom(200, 90, 30);  // BGR
  // Disparities fx * baseline / depth: 12 px for the wall, 24 px for the box.
  for (int view = 0; view < 2; ++view) {
    cv::Mat image(240, 320, CV_8UC3, wall);
    const int shift = view == 0 ? 0 : 24;
    cv::rectangle(image, cv::Rect(130 - shift, 60, 60, 60), top, cv::FILLED);
    cv::rectangle(image, cv::Rect(130 - shift, 120, 60, 60), bottom, cv::FILLED);
    (view == 0 ? pair.left : pair.right) = image;
  }
  return pair;
}

}  // namespace silhouette
