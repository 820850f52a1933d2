#include "silhouette/stereo/curves/curve_feature_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

namespace silhouette {
namespace {

Status FieldError(const char* field, const std::string& rule, double got) {
  std::ostringstream s;
  s << "curve_features." << field << ": " << rule << ", got " << got;
  return Status::InvalidArgument(s.str());
}

// A point selected at one scale (step 3 of the header).
struct Candidate {
  int index = 0;
  int scale_index = 0;
  double cost = 0;
};

// Higher cost wins; on an exact tie the larger scale, whose angle rests on longer arms.
bool Better(const Candidate& a, const Candidate& b) {
  return a.cost > b.cost || (a.cost == b.cost && a.scale_index > b.scale_index);
}

// normR_i = || p(i - n) - 2 p_i + p(i + n) || / n for every i, from `padded`, the boundary
// with `pad` >= n points of wrap-around on each side (padded[pad + i] = p_i).
void NormalisedCosts(const std::vector<cv::Point2d>& padded, int pad, int n,
                     std::vector<double>* cost) {
  const int count = static_cast<int>(cost->size());
  const double inv_n = 1.0 / n;
  for (int i = 0; i < count; ++i) {
    const cv::Point2d r = padded[pad + i - n] - 2.0 * padded[pad + i] + padded[pad + i + n];
    (*cost)[i] = std::sqrt(r.x * r.x + r.y * r.y) * inv_n;
  }
}

// True when cost[i] is the maximum within +-w along the (cyclic) boundary: strictly above
// the points before it and not below those after it, so a plateau yields its first point.
bool IsWindowMaximum(const std::vector<double>& cost, int i, int w) {
  const int count = static_cast<int>(cost.size());
  const double c = cost[i];
  for (int d = 1; d <= w; ++d) {
    const int before = i - d < 0 ? i - d + count : i - d;
    const int after = i + d >= count ? i + d - count : i + d;
    if (!(c > cost[before]) || c < cost[after]) return false;
  }
  return true;
}

Status CheckBoundary(const std::vector<cv::Point>& boundary, int min_points) {
  if (boundary.empty()) return Status::InvalidArgument("curve_features: boundary is empty");
  const int count = static_cast<int>(boundary.size());
  if (count < min_points) {
    return Status::InvalidArgument("curve_features: boundary has " + std::to_string(count) +
                                   " points, fewer than min_boundary_points (" +
                                   std::to_string(min_points) + ")");
  }
  for (int i = 0; i < count; ++i) {
    const cv::Point& a = boundary[i];
    const cv::Point& b = boundary[i + 1 == count ? 0 : i + 1];
    // In 64 bits: coordinates anywhere in int range must not overflow the difference.
    const long long dx = std::llabs(static_cast<long long>(b.x) - a.x);
    const long long dy = std::llabs(static_cast<long long>(b.y) - a.y);
    if (dx > 1 || dy > 1) {
      std::ostringstream s;
      s << "curve_features: boundary[" << i << "] (" << a.x << ", " << a.y << ") and boundary["
        << (i + 1) % count << "] (" << b.x << ", " << b.y
        << ") are not 8-neighbours (expected findContours with CHAIN_APPROX_NONE)";
      return Status::InvalidArgument(s.str());
    }
  }
  return Status::Ok();
}

// Twice the signed area (shoelace): its sign is the boundary's orientation.
double TwiceSignedArea(const std::vector<cv::Point2d>& points) {
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d& a = points[i];
    const cv::Point2d& b = points[i + 1 == points.size() ? 0 : i + 1];
    sum += a.x * b.y - b.x * a.y;
  }
  return sum;
}

// The boundary the costs are computed on: its samples and, for each, the index of the
// input pixel it stands for.
struct Samples {
  std::vector<cv::Point2d> points;
  std::vector<int> source;
};

// The input pixels smoothed along the boundary by a Gaussian of `sigma` points (none at
// 0), cyclically.
std::vector<cv::Point2d> Smoothed(const std::vector<cv::Point>& boundary, double sigma) {
  const int count = static_cast<int>(boundary.size());
  std::vector<cv::Point2d> out(count);
  if (sigma <= 0) {
    for (int i = 0; i < count; ++i) out[i] = cv::Point2d(boundary[i].x, boundary[i].y);
    return out;
  }
  const int radius = std::min(static_cast<int>(std::ceil(3 * sigma)), (count - 1) / 2);
  std::vector<double> weight(radius + 1);
  double total = 0;
  for (int d = 0; d <= radius; ++d) {
    weight[d] = std::exp(-0.5 * d * d / (sigma * sigma));
    total += d == 0 ? weight[d] : 2 * weight[d];
  }
  for (double& w : weight) w /= total;
  for (int i = 0; i < count; ++i) {
    // Relative to p_i, so that large coordinates lose no precision.
    const cv::Point2d origin(boundary[i].x, boundary[i].y);
    cv::Point2d sum(0, 0);
    for (int d = 1; d <= radius; ++d) {
      const cv::Point& a = boundary[i - d < 0 ? i - d + count : i - d];
      const cv::Point& b = boundary[i + d >= count ? i + d - count : i + d];
      sum += weight[d] * (cv::Point2d(a.x, a.y) + cv::Point2d(b.x, b.y) - 2.0 * origin);
    }
    out[i] = origin + sum;
  }
  return out;
}

// `points` (closed) resampled at equal steps of arc length, round(length) samples (steps
// of ~1 px); each sample's source is the nearer end of the segment it falls on.
Samples ByArcLength(const std::vector<cv::Point2d>& points) {
  const int count = static_cast<int>(points.size());
  std::vector<double> segment(count);
  double length = 0;
  for (int i = 0; i < count; ++i) {
    segment[i] = cv::norm(points[i + 1 == count ? 0 : i + 1] - points[i]);
    length += segment[i];
  }
  const int samples = std::max(3, static_cast<int>(std::lround(length)));
  const double step = length / samples;
  Samples out;
  out.points.reserve(samples);
  out.source.reserve(samples);
  int k = 0;         // current segment
  double start = 0;  // arc length at points[k]
  for (int s = 0; s < samples; ++s) {
    const double at = s * step;
    while (k + 1 < count && start + segment[k] < at) start += segment[k++];
    const double t = segment[k] > 0 ? std::clamp((at - start) / segment[k], 0.0, 1.0) : 0.0;
    const int next = k + 1 == count ? 0 : k + 1;
    out.points.push_back(points[k] + t * (points[next] - points[k]));
    out.source.push_back(t < 0.5 ? k : next);
  }
  return out;
}

// The input pixel within +-kTipSearchPixels of `around` with the largest cost
// || a - 2 q + b || for the arms' ends a, b: the tip of the digitised corner, which the
// smoothed samples place up to ~1 px beside it. Along a corner's arms that cost falls
// away from the tip at any angle under 180 deg, so the maximum is the tip.
constexpr int kTipSearchPixels = 2;
int TipPixel(const std::vector<cv::Point>& boundary, int around, const cv::Point2d& a,
             const cv::Point2d& b) {
  const int count = static_cast<int>(boundary.size());
  int best = around;
  double best_cost = -1;
  for (int d = -kTipSearchPixels; d <= kTipSearchPixels; ++d) {
    const int k = ((around + d) % count + count) % count;
    const cv::Point2d r = a + b - 2.0 * cv::Point2d(boundary[k].x, boundary[k].y);
    const double cost = r.dot(r);
    if (cost > best_cost) {
      best_cost = cost;
      best = k;
    }
  }
  return best;
}

}  // namespace

Status CurveFeatureDetector::Params::Validate() const {
  if (!(std::isfinite(largest_scale_fraction) && largest_scale_fraction > 0 &&
        largest_scale_fraction < 0.5)) {
    return FieldError("largest_scale_fraction", "must be in (0, 0.5)", largest_scale_fraction);
  }
  if (!(std::isfinite(scale_ratio) && scale_ratio > 1 && scale_ratio <= 4)) {
    return FieldError("scale_ratio", "must be in (1, 4]", scale_ratio);
  }
  if (min_scale_samples < 1 || min_scale_samples > 1000) {
    return FieldError("min_scale_samples", "must be in [1, 1000]", min_scale_samples);
  }
  if (!(std::isfinite(window_fraction) && window_fraction > 0 && window_fraction <= 4)) {
    return FieldError("window_fraction", "must be in (0, 4]", window_fraction);
  }
  if (!(std::isfinite(min_cost) && min_cost >= 0 && min_cost <= 2 * std::sqrt(2.0))) {
    // 2 sqrt 2 is the largest normR an 8-connected boundary can produce (a spike
    // folding back along a diagonal): a higher threshold would reject everything.
    return FieldError("min_cost", "must be in [0, 2 sqrt 2]", min_cost);
  }
  if (!(std::isfinite(smoothing_sigma_points) && smoothing_sigma_points >= 0 &&
        smoothing_sigma_points <= 10)) {
    return FieldError("smoothing_sigma_points", "must be in [0, 10]", smoothing_sigma_points);
  }
  // Five distinct scales of >= min_scale_samples each need 2 * n_5 < boundary points.
  if (min_boundary_points < 2 * (min_scale_samples + kScales - 1) + 1) {
    return FieldError("min_boundary_points", "must be > 2 * (min_scale_samples + 4)",
                      min_boundary_points);
  }
  return Status::Ok();
}

Result<std::array<int, CurveFeatureDetector::kScales>> CurveFeatureDetector::Scales(
    int samples) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  std::array<int, kScales> scales{};
  const double largest = params_.largest_scale_fraction * samples;
  for (int j = 0; j < kScales; ++j) {
    const double raw = largest / std::pow(params_.scale_ratio, kScales - 1 - j);
    int n = std::max(params_.min_scale_samples, static_cast<int>(std::lround(raw)));
    if (j > 0) n = std::max(n, scales[j - 1] + 1);  // strictly increasing after rounding
    scales[j] = n;
  }
  if (2 * scales[kScales - 1] >= samples) {
    return Status::InvalidArgument("curve_features: largest scale " +
                                   std::to_string(scales[kScales - 1]) + " reaches half of " +
                                   std::to_string(samples) + " boundary samples");
  }
  return scales;
}

Result<std::vector<CurveFeature>> CurveFeatureDetector::Detect(
    const std::vector<cv::Point>& boundary) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckBoundary(boundary, params_.min_boundary_points));
  Samples samples;
  if (params_.resample_by_arc_length) {
    samples = ByArcLength(Smoothed(boundary, params_.smoothing_sigma_points));
  } else {
    samples.points = Smoothed(boundary, params_.smoothing_sigma_points);
    samples.source.resize(boundary.size());
    for (size_t i = 0; i < boundary.size(); ++i) samples.source[i] = static_cast<int>(i);
  }
  const int count = static_cast<int>(samples.points.size());
  SILHOUETTE_ASSIGN_OR_RETURN(const auto scales, Scales(count));

  // The samples with n_5 of wrap-around on each side, so that the cost loops index
  // without modulo.
  const int pad = scales[kScales - 1];
  std::vector<cv::Point2d> padded(count + 2 * pad);
  for (int k = 0; k < count + 2 * pad; ++k)
    padded[k] = samples.points[((k - pad) % count + count) % count];

  // Step 2: normR at every point and scale.
  std::array<std::vector<double>, kScales> cost;
  for (int j = 0; j < kScales; ++j) {
    cost[j].resize(count);
    NormalisedCosts(padded, pad, scales[j], &cost[j]);
  }

  // Step 3: scale-space maxima. The cheap tests (threshold, adjacent scales) run first,
  // so the window test only runs near corners; the selection is the same in any order.
  std::vector<Candidate> selected;
  for (int j = 0; j < kScales; ++j) {
    const int w = std::max(1, static_cast<int>(std::lround(params_.window_fraction * scales[j])));
    const int window = std::min(w, (count - 1) / 2);
    for (int i = 0; i < count; ++i) {
      const double c = cost[j][i];
      if (c < params_.min_cost) continue;
      if (j > 0 && cost[j - 1][i] > c) continue;
      if (j + 1 < kScales && cost[j + 1][i] > c) continue;
      if (!IsWindowMaximum(cost[j], i, window)) continue;
      selected.push_back({i, j, c});
    }
  }
  if (selected.empty()) return std::vector<CurveFeature>{};

  // Step 4: curve areas along the boundary, each reduced to its best point.
  std::sort(selected.begin(), selected.end(), [](const Candidate& a, const Candidate& b) {
    return a.index < b.index || (a.index == b.index && a.scale_index < b.scale_index);
  });
  const auto linked = [&](const Candidate& a, const Candidate& b, int distance) {
    return 2 * distance <= scales[a.scale_index] + scales[b.scale_index];
  };
  std::vector<Candidate> best;  // one per area, in boundary order
  for (size_t k = 0; k < selected.size(); ++k) {
    const Candidate& c = selected[k];
    if (k > 0 && linked(selected[k - 1], c, c.index - selected[k - 1].index)) {
      if (Better(c, best.back())) best.back() = c;
    } else {
      best.push_back(c);
    }
  }
  // The first and the last area meet across the start of the boundary.
  if (best.size() > 1 && linked(selected.back(), selected.front(),
                                selected.front().index + count - selected.back().index)) {
    if (Better(best.front(), best.back())) best.back() = best.front();
    best.erase(best.begin());
  }

  // Step 5: angle, concavity and position of each feature.
  const cv::Rect box = cv::boundingRect(boundary);
  const double orientation = TwiceSignedArea(samples.points);
  std::vector<CurveFeature> features;
  features.reserve(best.size());
  for (const Candidate& c : best) {
    const int n = scales[c.scale_index];
    // The angle on the smoothed samples, the curve the cost was measured on: smoothing
    // pulls a corner's sample ~0.5-1 px inwards, which widens a 50-90 deg angle by up
    // to ~atan(1 / n) (<= 0.13 rad seen at n = 12), the same in both views of a stereo
    // pair; measured from the raw tip pixel instead, the angle is exact on clean masks
    // but a ragged mask's protruding pixel made it twice as noisy (a 120 px square with
    // 15 % of its edge pixels flipped: rms 5.2 against 2.7 deg).
    const cv::Point2d& p = padded[pad + c.index];
    const cv::Point2d& a = padded[pad + c.index - n];
    const cv::Point2d& b = padded[pad + c.index + n];
    const cv::Point2d u = a - p;
    const cv::Point2d v = b - p;
    const int source = TipPixel(boundary, samples.source[c.index], a, b);
    const cv::Point2d pixel(boundary[source].x, boundary[source].y);
    const double cross = u.x * v.y - u.y * v.x;
    CurveFeature f;
    f.point = pixel;
    f.boundary_index = source;
    f.scale_index = c.scale_index;
    f.scale = n;
    f.cost = c.cost;
    f.angle_rad = std::atan2(std::abs(cross), u.x * v.x + u.y * v.y);
    // The turn p(i-n) -> p -> p(i+n), (-u) x v = -cross, has the boundary's orientation
    // at a convex corner and the opposite one at a concave corner.
    f.concave = cross * orientation > 0;
    f.relative_column = box.width > 1 ? (pixel.x - box.x) / (box.width - 1) : 0.5;
    features.push_back(f);
  }
  std::sort(features.begin(), features.end(), [](const CurveFeature& a, const CurveFeature& b) {
    return a.boundary_index < b.boundary_index;
  });
  return features;
}

}  // namespace silhouette
