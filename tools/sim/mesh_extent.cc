#include "tools/sim/mesh_extent.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silhouette::sim {

double MaxVertexDistance(const TriangleMesh& mesh) {
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) used[t[k]] = 1;
  }
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < used.size(); ++i) {
    if (used[i]) points.push_back(mesh.vertices[i]);
  }
  if (points.size() < 2) return 0.0;

  // Lower bound: the extreme vertices along the 3 axes, 6 face and 4 space diagonals.
  std::vector<Eigen::Vector3d> directions;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        const Eigen::Vector3d d(x, y, z);
        // One of each opposite pair: the first non-zero component positive.
        const bool first_positive = x > 0 || (x == 0 && (y > 0 || (y == 0 && z > 0)));
        if (first_positive) directions.push_back(d.normalized());
      }
    }
  }
  std::vector<Eigen::Vector3d> extremes;
  for (const Eigen::Vector3d& d : directions) {
    auto [lo, hi] = std::minmax_element(
        points.begin(), points.end(),
        [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.dot(d) < b.dot(d); });
    extremes.push_back(*lo);
    extremes.push_back(*hi);
  }
  double best_sq = 0.0;
  for (size_t i = 0; i < extremes.size(); ++i) {
    for (size_t j = i + 1; j < extremes.size(); ++j) {
      best_sq = std::max(best_sq, (extremes[i] - extremes[j]).squaredNorm());
    }
  }

  // A pair beyond the bound L needs both ends at least L - R from the centre c, R the
  // largest distance from c; compare those, farthest from c first, and stop a row as
  // soon as the centre bound cannot beat the best pair.
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : points) box.extend(p);
  const Eigen::Vector3d c = box.center();
  std::vector<std::pair<double, Eigen::Vector3d>> by_radius;
  by_radius.reserve(points.size());
  double r_max = 0.0;
  for (const Eigen::Vector3d& p : points) r_max = std::max(r_max, (p - c).norm());
  const double cut = std::sqrt(best_sq) - r_max;
  for (const Eigen::Vector3d& p : points) {
    const double r = (p - c).norm();
    if (r >= cut) by_radius.emplace_back(r, p);
  }
  std::sort(by_radius.begin(), by_radius.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  double best = std::sqrt(best_sq);
  for (size_t i = 0; i + 1 < by_radius.size(); ++i) {
    if (by_radius[i].first + by_radius[i + 1].first <= best) break;
    for (size_t j = i + 1; j < by_radius.size(); ++j) {
      if (by_radius[i].first + by_radius[j].first <= best) break;
      const double d_sq = (by_radius[i].second - by_radius[j].second).squaredNorm();
      if (d_sq > best_sq) {
        best_sq = d_sq;
        best = std::sqrt(d_sq);
      }
    }
  }
  return best;
}

}  // namespace silhouette::sim
