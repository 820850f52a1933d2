#include "silhouette/scan/scan.h"

#include <cmath>

namespace silhouette {

Eigen::Isometry3d Pose::ToIsometry() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.normalized().toRotationMatrix();
  t.translation() = position;
  return t;
}

int Scan::CountValid() const {
  int n = 0;
  for (uint8_t v : valid) n += v != 0;
  return n;
}

Status Scan::Validate(double max_range_m) const {
  if (width <= 0) return Status::InvalidArgument("scan.width: must be positive, got " + std::to_string(width));
  if (height <= 0) return Status::InvalidArgument("scan.height: must be positive, got " + std::to_string(height));
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (points.size() != n) {
    return Status::InvalidArgument("scan.points: width*height = " + std::to_string(n) +
                                   " but " + std::to_string(points.size()) + " points given");
  }
  if (valid.size() != n) {
    return Status::InvalidArgument("scan.valid: expected " + std::to_string(n) + " flags, got " +
                                   std::to_string(valid.size()));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) {
      return Status::InvalidArgument("scan.points[" + std::to_string(i) +
                                     "]: marked valid but not finite");
    }
    if (p.norm() > max_range_m) {
      return Status::InvalidArgument("scan.points[" + std::to_string(i) + "]: range " +
                                     std::to_string(p.norm()) + " m exceeds " +
                                     std::to_string(max_range_m) + " m");
    }
  }
  if (!pose.position.allFinite() || !pose.orientation.coeffs().allFinite() ||
      pose.orientation.norm() < 1e-6) {
    return Status::InvalidArgument("scan.pose: not finite or zero quaternion");
  }
  return Status::Ok();
}

}  // namespace silhouette
