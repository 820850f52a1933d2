#include "tests/testing/scan_fixtures.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace silhouette::testing {

FixtureScene WallFloorBoxScene() {
  FixtureScene s;
  s.planes.push_back({Eigen::Vector3d::UnitX(), 6.0, PointLabel::kObject});
  s.planes.push_back({-Eigen::Vector3d::UnitZ(), 1.0, PointLabel::kFloor});
  s.boxes.push_back({Eigen::Vector3d(3.0, -0.4, -1.0), Eigen::Vector3d(3.4, 0.4, 0.2)});
  return s;
}

FixtureScene WallFloorTwoBoxesScene() {
  FixtureScene s = WallFloorBoxScene();
  s.boxes.push_back({Eigen::Vector3d(4.5, 1.2, -1.0), Eigen::Vector3d(4.8, 1.8, -0.2)});
  return s;
}

Eigen::Vector3d Direction(double azimuth_rad, double elevation_rad) {
  return {std::cos(elevation_rad) * std::cos(azimuth_rad),
          std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad)};
}

std::optional<std::pair<double, int>> CastRay(const FixtureScene& scene,
                                              const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& dir) {
  double best = std::numeric_limits<double>::infinity();
  int which = -1;
  for (size_t i = 0; i < scene.planes.size(); ++i) {
    const FixturePlane& p = scene.planes[i];
    const double along = p.normal.dot(dir);
    if (along <= 1e-12) continue;
    const double t = (p.offset_m - p.normal.dot(origin)) / along;
    if (t > 0 && t < best) best = t, which = static_cast<int>(i);
  }
  for (size_t i = 0; i < scene.boxes.size(); ++i) {
    const FixtureBox& b = scene.boxes[i];
    double t_near = -std::numeric_limits<double>::infinity();
    double t_far = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (std::fabs(dir[k]) < 1e-12) {
        miss = origin[k] < b.min_m[k] || origin[k] > b.max_m[k];
        continue;
      }
      double t0 = (b.min_m[k] - origin[k]) / dir[k], t1 = (b.max_m[k] - origin[k]) / dir[k];
      if (t0 > t1) std::swap(t0, t1);
      t_near = std::max(t_near, t0);
      t_far = std::min(t_far, t1);
    }
    if (miss || t_near > t_far || t_near <= 0) continue;
    if (t_near < best) best = t_near, which = static_cast<int>(scene.planes.size() + i);
  }
  if (which < 0) return std::nullopt;
  return std::make_pair(best, which);
}

FixtureScan MakeFixtureScan(const FixtureScene& scene, const FixtureGrid& grid) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  FixtureScan out;
  Scan& scan = out.scan;
  scan.width = grid.width;
  scan.height = grid.height;
  const int n = grid.width * grid.height;
  scan.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  scan.valid.assign(n, 0);
  out.labels.assign(n, PointLabel::kInvalid);
  out.surface.assign(n, -1);
  const auto step = [](double first, double last, int count) {
    return count > 1 ? (last - first) / (count - 1) : 0.0;
  };
  const double d_az = step(grid.azimuth_first_deg, grid.azimuth_last_deg, grid.width);
  const double d_el = step(grid.elevation_first_deg, grid.elevation_last_deg, grid.height);
  for (int r = 0; r < grid.height; ++r) {
    for (int c = 0; c < grid.width; ++c) {
      const Eigen::Vector3d dir = Direction((grid.azimuth_first_deg + c * d_az) * kDeg,
                                            (grid.elevation_first_deg + r * d_el) * kDeg);
      const auto hit = CastRay(scene, Eigen::Vector3d::Zero(), dir);
      if (!hit) continue;
      const int i = scan.Index(r, c);
      scan.points[i] = (hit->first * dir).cast<float>();
      scan.valid[i] = 1;
      out.surface[i] = hit->second;
      out.labels[i] = hit->second < static_cast<int>(scene.planes.size())
                          ? scene.planes[hit->second].label
                          : PointLabel::kObject;
    }
  }
  return out;
}

}  // namespace silhouette::testing
