#include "silhouette/range_image/sensor_resolution.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silhouette {
namespace {

// Median of `v` (reordered); 0 when empty.
double Median(std::vector<double>& v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double AngularSteps::cell_side_rad() const {
  const bool h = horizontal_pairs >= kMinPairs && horizontal_rad > 0;
  const bool v = vertical_pairs >= kMinPairs && vertical_rad > 0;
  if (h && v) return std::sqrt(horizontal_rad * vertical_rad);
  return h ? horizontal_rad : (v ? vertical_rad : 0.0);
}

AngularSteps MedianAngularSteps(const Scan& scan, int max_pairs) {
  AngularSteps out;
  if (scan.width <= 0 || scan.height <= 0 || max_pairs < 1) return out;
  // A lattice of about max_pairs cells: every stride-th row and column.
  const double cells = static_cast<double>(scan.width) * scan.height;
  const int stride = std::max(1, static_cast<int>(std::sqrt(cells / max_pairs)));
  std::vector<double> horizontal, vertical;
  // The angle between two directions, atan2(|a x b|, a . b): accurate for tiny angles.
  const auto angle = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    const Eigen::Vector3d x = a.cast<double>(), y = b.cast<double>();
    return std::atan2(x.cross(y).norm(), x.dot(y));
  };
  for (int row = 0; row < scan.height; row += stride) {
    for (int col = 0; col < scan.width; col += stride) {
      const int i = scan.Index(row, col);
      if (!scan.IsValid(i)) continue;
      const Eigen::Vector3f& p = scan.points[static_cast<size_t>(i)];
      if (col + 1 < scan.width && scan.IsValid(i + 1)) {
        const double a = angle(p, scan.points[static_cast<size_t>(i) + 1]);
        if (a > 0) horizontal.push_back(a);
      }
      if (row + 1 < scan.height && scan.IsValid(i + scan.width)) {
        const double a = angle(p, scan.points[static_cast<size_t>(i + scan.width)]);
        if (a > 0) vertical.push_back(a);
      }
    }
  }
  out.horizontal_pairs = static_cast<int>(horizontal.size());
  out.vertical_pairs = static_cast<int>(vertical.size());
  out.horizontal_rad = Median(horizontal);
  out.vertical_rad = Median(vertical);
  return out;
}

}  // namespace silhouette
