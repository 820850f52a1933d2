#include "silhouette/floor/support_plane.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/floor/point_moments.h"

namespace silhouette {
namespace {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0;
};

// Flips the plane so that the scanner (the origin) lies on its positive side.
Plane TowardsScanner(Plane p) {
  if (p.d < 0) p.n = -p.n, p.d = -p.d;
  return p;
}

std::optional<Plane> ThroughThree(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  // Nearly collinear points (sides of millimetres and less) define no plane.
  if (!(len > 1e-9)) return std::nullopt;
  Plane p;
  p.n = n / len;
  p.d = -p.n.dot(a);
  return TowardsScanner(p);
}

// The least-squares plane of the points summed in `mo`, facing the scanner.
std::optional<Plane> FitPlane(const PointMoments& mo) {
  const std::optional<PointMoments::Fit> fit = mo.PlaneFit();
  if (!fit) return std::nullopt;
  Plane p;
  p.n = fit->normal;
  p.d = -p.n.dot(fit->centroid);
  return TowardsScanner(p);
}

struct Candidate {
  Plane plane;
  int support = 0;            // sample inliers
  double mean_elevation = 0;  // of those inliers, rad
};

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

Eigen::Quaterniond SupportPlane::LevelledFromScanner() const {
  return Eigen::Quaterniond::FromTwoVectors(normal, Eigen::Vector3d::UnitZ());
}

void RejectFloorAboveSupport(const Scan& scan, const SupportPlane& plane, double max_height_m,
                             double grade, LabelGrid& labels) {
  const Eigen::Vector3f n = plane.normal.cast<float>();
  const float offset = static_cast<float>(plane.offset), base = static_cast<float>(max_height_m);
  const float g = static_cast<float>(grade);
  const size_t count = std::min(labels.size(), scan.points.size());
  for (size_t i = 0; i < count; ++i) {
    if (labels[i] != PointLabel::kFloor) continue;
    const Eigen::Vector3f& p = scan.points[i];
    const float along_normal = n.dot(p);
    const float along_plane =
        std::sqrt(std::max(0.0f, p.squaredNorm() - along_normal * along_normal));
    if (along_normal + offset > base + g * along_plane) labels[i] = PointLabel::kObject;
  }
}

bool HasNoPose(const Scan& scan) {
  const Eigen::Quaterniond& q = scan.pose.orientation;
  return scan.pose.position.norm() <= 1e-9 &&
         q.normalized().angularDistance(Eigen::Quaterniond::Identity()) <= 1e-9;
}

Status SupportPlaneFinder::Params::Validate() const {
  const std::string f = "SupportPlaneFinder.Params.";
  if (sample_points < 3) {
    return Status::InvalidArgument(f + "sample_points: must be >= 3, got " +
                                   std::to_string(sample_points));
  }
  if (iterations < 1) {
    return Status::InvalidArgument(f + "iterations: must be >= 1, got " +
                                   std::to_string(iterations));
  }
  if (!(std::isfinite(inlier_distance_m) && inlier_distance_m > 0)) {
    return Status::InvalidArgument(f + "inlier_distance_m: must be finite and > 0, got " +
                                   Num(inlier_distance_m));
  }
  if (!(max_tilt.radians() >= 0 && max_tilt.radians() < std::numbers::pi / 2)) {
    return Status::InvalidArgument(f + "max_tilt: must lie in [0, 90) deg, got " +
                                   Num(max_tilt.degrees()) + " deg");
  }
  if (!(std::isfinite(min_sensor_height_m) && min_sensor_height_m >= 0)) {
    return Status::InvalidArgument(f + "min_sensor_height_m: must be finite and >= 0, got " +
                                   Num(min_sensor_height_m));
  }
  if (!(min_support_fraction > 0 && min_support_fraction <= 1)) {
    return Status::InvalidArgument(f + "min_support_fraction: must lie in (0, 1], got " +
                                   Num(min_support_fraction));
  }
  if (!(max_below_fraction >= 0 && max_below_fraction <= 1)) {
    return Status::InvalidArgument(f + "max_below_fraction: must lie in [0, 1], got " +
                                   Num(max_below_fraction));
  }
  if (max_planes < 1) {
    return Status::InvalidArgument(f + "max_planes: must be >= 1, got " +
                                   std::to_string(max_planes));
  }
  if (!(low_preference > 0 && low_preference <= 1)) {
    return Status::InvalidArgument(f + "low_preference: must lie in (0, 1], got " +
                                   Num(low_preference));
  }
  if (refits < 0) {
    return Status::InvalidArgument(f + "refits: must be >= 0, got " + std::to_string(refits));
  }
  if (refit_points < 3) {
    return Status::InvalidArgument(f + "refit_points: must be >= 3, got " +
                                   std::to_string(refit_points));
  }
  return Status::Ok();
}

Result<SupportPlane> SupportPlaneFinder::Find(const Scan& scan,
                                              const Eigen::Vector3d& up_axis) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (!up_axis.allFinite() || !(up_axis.norm() > 1e-9)) {
    return Status::InvalidArgument("up: must be a finite, non-zero vector");
  }
  SILHOUETTE_RETURN_IF_ERROR(scan.Validate());
  const Params& p = params_;
  const Eigen::Vector3d up = up_axis.normalized();
  const double cos_tilt = std::cos(p.max_tilt.radians());
  const auto admissible = [&](const Plane& q) {
    return q.n.dot(up) >= cos_tilt && q.d >= p.min_sensor_height_m;
  };

  std::vector<int> valid;
  valid.reserve(static_cast<size_t>(scan.size()));
  for (int i = 0; i < scan.size(); ++i) {
    if (scan.IsValid(i)) valid.push_back(i);
  }
  if (valid.size() < 3) {
    return Status::NotFound("support plane: " + std::to_string(valid.size()) + " valid points");
  }

  // The sample, drawn with replacement (a repeated point is harmless), in float arrays
  // for the inlier counts, the hot loop.
  std::mt19937_64 rng(p.seed);
  const int n = static_cast<int>(std::min<size_t>(valid.size(), p.sample_points));
  std::vector<Eigen::Vector3d> sample(static_cast<size_t>(n));
  if (static_cast<size_t>(n) == valid.size()) {
    for (int k = 0; k < n; ++k) sample[k] = scan.points[valid[k]].cast<double>();
  } else {
    std::uniform_int_distribution<size_t> pick(0, valid.size() - 1);
    for (int k = 0; k < n; ++k) sample[k] = scan.points[valid[pick(rng)]].cast<double>();
  }
  const int min_support =
      std::max(3, static_cast<int>(std::ceil(p.min_support_fraction * static_cast<double>(n))));
  const float tol = static_cast<float>(p.inlier_distance_m);

  std::vector<uint8_t> taken(static_cast<size_t>(n), 0);
  std::vector<int> rest;
  std::vector<float> xs, ys, zs;
  std::vector<Candidate> candidates;
  for (int plane = 0; plane < p.max_planes; ++plane) {
    rest.clear();
    for (int k = 0; k < n; ++k) {
      if (!taken[k]) rest.push_back(k);
    }
    const int m = static_cast<int>(rest.size());
    if (m < min_support) break;
    xs.resize(m), ys.resize(m), zs.resize(m);
    for (int k = 0; k < m; ++k) {
      const Eigen::Vector3d& q = sample[rest[k]];
      xs[k] = static_cast<float>(q.x()), ys[k] = static_cast<float>(q.y());
      zs[k] = static_cast<float>(q.z());
    }
    const auto count = [&](const Plane& q) {
      const float a = static_cast<float>(q.n.x()), b = static_cast<float>(q.n.y());
      const float c = static_cast<float>(q.n.z()), d = static_cast<float>(q.d);
      int hits = 0;
      for (int k = 0; k < m; ++k) hits += std::fabs(a * xs[k] + b * ys[k] + c * zs[k] + d) <= tol;
      return hits;
    };
    std::uniform_int_distribution<int> pick(0, m - 1);
    Plane best;
    int best_count = 0;
    for (int it = 0; it < p.iterations; ++it) {
      const int a = pick(rng), b = pick(rng), c = pick(rng);
      if (a == b || b == c || a == c) continue;
      const std::optional<Plane> q =
          ThroughThree(sample[rest[a]], sample[rest[b]], sample[rest[c]]);
      if (!q || !admissible(*q)) continue;
      const int hits = count(*q);
      if (hits > best_count) best_count = hits, best = *q;
    }
    if (best_count < min_support) break;
    // Least squares on the sample's inliers sharpens the three-point plane before the
    // inliers are set aside.
    for (int r = 0; r < p.refits; ++r) {
      PointMoments mo;
      for (int k = 0; k < m; ++k) {
        if (std::fabs(best.n.dot(sample[rest[k]]) + best.d) <= p.inlier_distance_m) {
          mo.Add(sample[rest[k]]);
        }
      }
      const std::optional<Plane> fit = FitPlane(mo);
      if (!fit || !admissible(*fit)) break;
      best = *fit;
    }
    Candidate cand;
    cand.plane = best;
    double elevation = 0;
    for (int k = 0; k < m; ++k) {
      const Eigen::Vector3d& q = sample[rest[k]];
      if (std::fabs(best.n.dot(q) + best.d) > p.inlier_distance_m) continue;
      taken[rest[k]] = 1;
      ++cand.support;
      elevation += std::atan2(q.z(), std::hypot(q.x(), q.y()));
    }
    if (cand.support < min_support) break;
    cand.mean_elevation = elevation / cand.support;
    int below = 0;
    for (const Eigen::Vector3d& q : sample) below += best.n.dot(q) + best.d < -p.inlier_distance_m;
    if (below <= p.max_below_fraction * n) candidates.push_back(cand);
  }
  if (candidates.empty()) {
    return Status::NotFound("support plane: no plane within " + Num(p.max_tilt.degrees()) +
                            " deg of the up axis, " + Num(p.min_sensor_height_m) +
                            " m or more below it, holding " + Num(100 * p.min_support_fraction) +
                            " % of the points and little beneath it");
  }

  int largest = 0;
  for (const Candidate& c : candidates) largest = std::max(largest, c.support);
  const Candidate* chosen = nullptr;
  for (const Candidate& c : candidates) {
    if (c.support < p.low_preference * largest) continue;
    if (!chosen || c.mean_elevation < chosen->mean_elevation) chosen = &c;
  }

  // Refit to every scan point near the chosen plane.
  Plane plane = chosen->plane;
  const auto inliers_of = [&](const Plane& q, PointMoments* mo, size_t stride) {
    int hits = 0;
    for (size_t k = 0; k < valid.size(); k += stride) {
      const Eigen::Vector3d x = scan.points[valid[k]].cast<double>();
      if (std::fabs(q.n.dot(x) + q.d) > p.inlier_distance_m) continue;
      ++hits;
      if (mo) mo->Add(x);
    }
    return hits;
  };
  const size_t refit_stride =
      std::max<size_t>(1, valid.size() / static_cast<size_t>(std::max(1, p.refit_points)));
  for (int r = 0; r < p.refits; ++r) {
    PointMoments mo;
    inliers_of(plane, &mo, refit_stride);
    const std::optional<Plane> fit = FitPlane(mo);
    if (!fit || !admissible(*fit)) break;
    plane = *fit;
  }
  SupportPlane out;
  out.normal = plane.n;
  out.offset = plane.d;
  out.inliers = inliers_of(plane, nullptr, 1);
  out.tilt_rad = std::acos(std::clamp(plane.n.dot(up), -1.0, 1.0));
  return out;
}

}  // namespace silhouette
