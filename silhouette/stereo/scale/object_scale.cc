#include "silhouette/stereo/scale/object_scale.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "silhouette/core/statistics.h"

namespace silhouette {
namespace {

Status FieldError(const char* field, const std::string& rule, double got) {
  std::ostringstream s;
  s << "object_scale." << field << ": " << rule << ", got " << got;
  return Status::InvalidArgument(s.str());
}

}  // namespace

Status ObjectScale::Params::Validate() const {
  if (min_matches < 2) return FieldError("min_matches", "must be >= 2", min_matches);
  if (!(std::isfinite(max_depth_from_median_m) && max_depth_from_median_m >= 0)) {
    return FieldError("max_depth_from_median_m", "must be finite and >= 0 (0: off)",
                      max_depth_from_median_m);
  }
  return Status::Ok();
}

Result<ObjectScaleMeasurement> ObjectScale::Measure(const std::vector<StereoMatch>& matches) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  std::vector<double> depths;
  depths.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!matches[i].point.allFinite()) {
      return Status::InvalidArgument("matches[" + std::to_string(i) + "].point: not finite");
    }
    depths.push_back(matches[i].point.z());
  }
  auto too_few = [&](size_t kept) {
    std::string m = "too few stereo matches for a 3D scale: " + std::to_string(kept);
    if (kept != matches.size()) {
      m += " of " + std::to_string(matches.size()) + " within " +
           std::to_string(params_.max_depth_from_median_m) + " m of the median depth";
    }
    return Status::FailedPrecondition(m + " (need " + std::to_string(params_.min_matches) + ")");
  };
  if (static_cast<int>(matches.size()) < params_.min_matches) return too_few(matches.size());

  ObjectScaleMeasurement out;
  out.median_depth_m = Median(depths);
  std::vector<int> kept;
  kept.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    if (params_.max_depth_from_median_m == 0 ||
        std::abs(depths[i] - out.median_depth_m) <= params_.max_depth_from_median_m) {
      kept.push_back(static_cast<int>(i));
    }
  }
  if (static_cast<int>(kept.size()) < params_.min_matches) return too_few(kept.size());
  out.points_used = static_cast<int>(kept.size());

  std::vector<Eigen::Vector3d> points;
  points.reserve(kept.size());
  for (int i : kept) points.push_back(matches[i].point);
  const FarthestPairResult far = FarthestPair(points);
  out.first = kept[far.first];
  out.second = kept[far.second];
  out.scale_m = far.distance;
  return out;
}

FarthestPairResult FarthestPair(const std::vector<Eigen::Vector3d>& points) {
  FarthestPairResult out;
  double best_sq = -1;
  for (size_t a = 0; a < points.size(); ++a) {
    for (size_t b = a + 1; b < points.size(); ++b) {
      const double d_sq = (points[a] - points[b]).squaredNorm();
      if (d_sq > best_sq) {
        best_sq = d_sq;
        out.first = static_cast<int>(a);
        out.second = static_cast<int>(b);
      }
    }
  }
  out.distance = best_sq < 0 ? 0 : std::sqrt(best_sq);
  return out;
}

Result<double> ErrorP(double train_d, double test_d) {
  if (!(std::isfinite(train_d) && train_d >= 0)) {
    return Status::InvalidArgument("error_p.train_d: must be finite and >= 0, got " +
                                   std::to_string(train_d));
  }
  if (!(std::isfinite(test_d) && test_d >= 0)) {
    return Status::InvalidArgument("error_p.test_d: must be finite and >= 0, got " +
                                   std::to_string(test_d));
  }
  if (train_d + test_d == 0) {
    return Status::InvalidArgument("error_p: train_d and test_d are both 0");
  }
  return std::abs(train_d - test_d) / (train_d + test_d) * 100.0;
}

}  // namespace silhouette
