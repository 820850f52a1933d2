#include "silhouette/scan/ring_viewpoint.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

namespace silhouette {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
// Nearer than this (horizontally) to the centre being tried, a point's elevation is
// ill-conditioned in the centre: left out of that step.
constexpr double kMinHorizontalM = 1.0;
// Beam ids beyond this are left out (RingOrganizer refuses them; drivers publish uint16).
constexpr int kMaxBeamId = 65535;

struct Sample {
  Eigen::Vector3d p;
  int ring;  // dense index
};

// Robust RMS (Huber) of the ring-centred elevation residuals from `centre`, and with
// `step` not null the Gauss-Newton step from there. `weights` carries the IRLS weights
// between calls (the ring means are weighted by them).
double Evaluate(const std::vector<Sample>& samples, int ring_count, const Eigen::Vector3d& centre,
                double huber_rad, std::vector<double>* weights, Eigen::Vector3d* step) {
  const size_t n = samples.size();
  std::vector<double> e(n), w_used(n);
  std::vector<Eigen::Vector3d> jac(n);
  std::vector<double> sum_w(ring_count, 0.0), sum_e(ring_count, 0.0);
  std::vector<Eigen::Vector3d> sum_j(ring_count, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = samples[i].p - centre;
    const double rho2 = d.x() * d.x() + d.y() * d.y();
    const double rho = std::sqrt(rho2);
    w_used[i] = rho < kMinHorizontalM ? 0.0 : (*weights)[i];
    if (w_used[i] == 0.0) continue;
    const double q = rho2 + d.z() * d.z();
    e[i] = std::atan2(d.z(), rho);
    // d(elevation)/d(centre): the centre moves opposite to the point's offset.
    jac[i] = Eigen::Vector3d(d.z() * d.x() / (rho * q), d.z() * d.y() / (rho * q), -rho / q);
    const int r = samples[i].ring;
    sum_w[r] += w_used[i];
    sum_e[r] += w_used[i] * e[i];
    sum_j[r] += w_used[i] * jac[i];
  }
  double cost = 0.0, count = 0.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    if (w_used[i] == 0.0) continue;
    const int r = samples[i].ring;
    if (sum_w[r] <= 0.0) continue;
    const double res = e[i] - sum_e[r] / sum_w[r];
    const Eigen::Vector3d j = jac[i] - sum_j[r] / sum_w[r];
    const double a = std::abs(res);
    cost += a <= huber_rad ? res * res : 2.0 * huber_rad * a - huber_rad * huber_rad;
    count += 1.0;
    const double w = a <= huber_rad ? 1.0 : huber_rad / a;
    (*weights)[i] = w;
    h += w * j * j.transpose();
    g += w * j * res;
  }
  if (step) {
    const Eigen::Vector3d s = h.ldlt().solve(-g);
    *step = s.allFinite() ? s : Eigen::Vector3d::Zero();
  }
  return count > 0 ? std::sqrt(cost / count) : 0.0;
}

}  // namespace

Status RingViewpointParams::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (max_samples < 16) {
    return Status::InvalidArgument("max_samples: must be >= 16, got " +
                                   std::to_string(max_samples));
  }
  if (!positive(max_distance_m)) {
    return Status::InvalidArgument("max_distance_m: must be finite and > 0");
  }
  if (!positive(huber_deg)) {
    return Status::InvalidArgument("huber_deg: must be finite and > 0");
  }
  if (max_iterations < 1) {
    return Status::InvalidArgument("max_iterations: must be >= 1");
  }
  if (!positive(step_tolerance_m)) {
    return Status::InvalidArgument("step_tolerance_m: must be finite and > 0");
  }
  if (!(max_spread_ratio > 0 && max_spread_ratio <= 1)) {
    return Status::InvalidArgument("max_spread_ratio: must be in (0, 1]");
  }
  if (!(std::isfinite(min_offset_m) && min_offset_m >= 0 && positive(max_offset_m) &&
        min_offset_m < max_offset_m)) {
    return Status::InvalidArgument("min_offset_m, max_offset_m: need 0 <= min < max, both finite");
  }
  return Status::Ok();
}

Result<RingViewpoint> EstimateRingViewpoint(const std::vector<Eigen::Vector3f>& points,
                                            const std::vector<int>& rings,
                                            const RingViewpointParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (points.size() != rings.size()) {
    return Status::InvalidArgument("EstimateRingViewpoint: " + std::to_string(rings.size()) +
                                   " ring ids for " + std::to_string(points.size()) + " points");
  }
  const auto usable = [&](size_t i) {
    const Eigen::Vector3f& p = points[i];
    return rings[i] >= 0 && rings[i] <= kMaxBeamId && p.allFinite() && p.squaredNorm() > 0.0f &&
           p.head<2>().norm() <= params.max_distance_m;
  };
  size_t total = 0;
  for (size_t i = 0; i < points.size(); ++i) total += usable(i);
  const size_t stride = std::max<size_t>(1, total / static_cast<size_t>(params.max_samples));
  std::vector<Sample> samples;
  std::vector<int> dense_of_ring;
  std::vector<int> per_ring;
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!usable(i) || k++ % stride != 0) continue;
    const int id = rings[i];
    if (id >= static_cast<int>(dense_of_ring.size())) dense_of_ring.resize(id + 1, -1);
    if (dense_of_ring[id] < 0) {
      dense_of_ring[id] = static_cast<int>(per_ring.size());
      per_ring.push_back(0);
    }
    ++per_ring[dense_of_ring[id]];
    samples.push_back({points[i].cast<double>(), dense_of_ring[id]});
  }
  int rings_used = 0;
  for (int c : per_ring) rings_used += c >= 3;
  RingViewpoint out;
  if (rings_used < 2) return out;

  const double huber = params.huber_deg / kDegPerRad;
  std::vector<double> weights(samples.size(), 1.0);
  // Two IRLS passes at the origin settle its weights before its spread is taken.
  Evaluate(samples, static_cast<int>(per_ring.size()), Eigen::Vector3d::Zero(), huber, &weights,
           nullptr);
  out.spread_at_origin_deg = Evaluate(samples, static_cast<int>(per_ring.size()),
                                      Eigen::Vector3d::Zero(), huber, &weights, nullptr) *
                             kDegPerRad;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::fill(weights.begin(), weights.end(), 1.0);
  double cost = 0.0;
  for (int it = 0; it < params.max_iterations; ++it) {
    Eigen::Vector3d step;
    cost = Evaluate(samples, static_cast<int>(per_ring.size()), centre, huber, &weights, &step);
    // Halve a step that does not lower the cost (with the weights it was taken under).
    double moved = 0.0;
    for (int half = 0; half < 8; ++half) {
      std::vector<double> trial_weights = weights;
      const double trial = Evaluate(samples, static_cast<int>(per_ring.size()), centre + step,
                                    huber, &trial_weights, nullptr);
      if (trial <= cost) {
        centre += step;
        moved = step.norm();
        break;
      }
      step *= 0.5;
    }
    if (centre.norm() > params.max_offset_m) return out;
    if (moved < params.step_tolerance_m) break;
  }
  std::vector<double> final_weights(samples.size(), 1.0);
  Evaluate(samples, static_cast<int>(per_ring.size()), centre, huber, &final_weights, nullptr);
  out.spread_at_centre_deg =
      Evaluate(samples, static_cast<int>(per_ring.size()), centre, huber, &final_weights, nullptr) *
      kDegPerRad;
  const double offset = centre.norm();
  if (offset > params.min_offset_m && offset < params.max_offset_m &&
      out.spread_at_centre_deg <= params.max_spread_ratio * out.spread_at_origin_deg) {
    out.centre = centre.cast<float>();
    out.moved = true;
  }
  return out;
}

}  // namespace silhouette
