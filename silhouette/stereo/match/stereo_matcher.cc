#include "silhouette/stereo/match/stereo_matcher.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>

namespace silhouette {
namespace {

Status FieldError(const char* field, const std::string& rule, double got) {
  std::ostringstream s;
  s << "stereo_matcher." << field << ": " << rule << ", got " << got;
  return Status::InvalidArgument(s.str());
}

Status CheckFeatures(const std::vector<CurveFeature>& features, const char* view) {
  for (size_t i = 0; i < features.size(); ++i) {
    const CurveFeature& f = features[i];
    const char* bad = nullptr;
    if (!std::isfinite(f.point.x) || !std::isfinite(f.point.y)) {
      bad = "point";
    } else if (!std::isfinite(f.angle_rad)) {
      bad = "angle_rad";
    } else if (!std::isfinite(f.relative_column)) {
      bad = "relative_column";
    }
    if (bad != nullptr) {
      return Status::InvalidArgument(std::string(view) + "[" + std::to_string(i) + "]." + bad +
                                     ": not finite");
    }
  }
  return Status::Ok();
}

// The best candidate seen so far for one feature.
struct Best {
  double cost = std::numeric_limits<double>::infinity();
  int index = -1;
};

}  // namespace

Status StereoMatcher::Params::Validate() const {
  if (!(std::isfinite(row_tolerance_px) && row_tolerance_px > 0)) {
    return FieldError("row_tolerance_px", "must be finite and > 0", row_tolerance_px);
  }
  if (!(std::isfinite(relative_column_tolerance) && relative_column_tolerance > 0)) {
    return FieldError("relative_column_tolerance", "must be finite and > 0",
                      relative_column_tolerance);
  }
  if (!(std::isfinite(angle_tolerance_rad) && angle_tolerance_rad > 0)) {
    return FieldError("angle_tolerance_rad", "must be finite and > 0", angle_tolerance_rad);
  }
  if (max_scale_index_difference < 0) {
    return FieldError("max_scale_index_difference", "must be >= 0", max_scale_index_difference);
  }
  if (!(std::isfinite(min_disparity_px) && min_disparity_px > 0)) {
    return FieldError("min_disparity_px", "must be finite and > 0", min_disparity_px);
  }
  if (!(std::isfinite(max_disparity_px) && max_disparity_px >= min_disparity_px)) {
    return FieldError("max_disparity_px", "must be finite and >= min_disparity_px",
                      max_disparity_px);
  }
  if (min_features < 1) return FieldError("min_features", "must be >= 1", min_features);
  return Status::Ok();
}

Result<std::vector<StereoMatch>> StereoMatcher::Match(const std::vector<CurveFeature>& left,
                                                      const std::vector<CurveFeature>& right,
                                                      const StereoCalibration& calibration) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(calibration.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckFeatures(left, "left"));
  SILHOUETTE_RETURN_IF_ERROR(CheckFeatures(right, "right"));
  const int min = params_.min_features;
  if (static_cast<int>(left.size()) < min || static_cast<int>(right.size()) < min) {
    return Status::FailedPrecondition(
        "too few curve features to match: left " + std::to_string(left.size()) + ", right " +
        std::to_string(right.size()) + " (need " + std::to_string(min) + " in each view)");
  }

  // Every gate but the row; the cost of a candidate without its row term.
  const double scale_norm = params_.max_scale_index_difference + 1.0;
  auto off_row_cost = [&](const CurveFeature& l, const CurveFeature& r, double* cost) {
    const double disparity = l.point.x - r.point.x;
    if (disparity < params_.min_disparity_px || disparity > params_.max_disparity_px) {
      return false;
    }
    const double d_rel = std::abs(l.relative_column - r.relative_column);
    const double d_angle = std::abs(l.angle_rad - r.angle_rad);
    const int d_scale = std::abs(l.scale_index - r.scale_index);
    if (d_rel > params_.relative_column_tolerance || d_angle > params_.angle_tolerance_rad ||
        d_scale > params_.max_scale_index_difference) {
      return false;
    }
    const double a = d_rel / params_.relative_column_tolerance;
    const double b = d_angle / params_.angle_tolerance_rad;
    const double c = d_scale / scale_norm;
    *cost = a * a + b * b + c * c;
    return true;
  };

  std::vector<Best> best_right(left.size()), best_left(right.size());
  bool some_pair_on_a_row = false;
  for (size_t i = 0; i < left.size(); ++i) {
    for (size_t j = 0; j < right.size(); ++j) {
      const double dy = std::abs(left[i].point.y - right[j].point.y);
      if (dy > params_.row_tolerance_px) continue;
      some_pair_on_a_row = true;
      double cost = 0;
      if (!off_row_cost(left[i], right[j], &cost)) continue;
      const double r = dy / params_.row_tolerance_px;
      cost += r * r;
      // Strict comparisons: on ties the lower index, seen first, stays.
      if (cost < best_right[i].cost) best_right[i] = {cost, static_cast<int>(j)};
      if (cost < best_left[j].cost) best_left[j] = {cost, static_cast<int>(i)};
    }
  }
  const std::string unrectified =
      "the stereo pair looks unrectified (rectify both images with the calibration first): ";
  if (!some_pair_on_a_row) {
    std::ostringstream s;
    s << unrectified << "no left/right curve-feature pair lies on the same row within "
      << params_.row_tolerance_px << " px";
    return Status::FailedPrecondition(s.str());
  }

  std::vector<StereoMatch> matches;
  for (size_t i = 0; i < left.size(); ++i) {
    const int j = best_right[i].index;
    if (j < 0 || best_left[j].index != static_cast<int>(i)) continue;
    StereoMatch m;
    m.left = static_cast<int>(i);
    m.right = j;
    m.disparity = left[i].point.x - right[j].point.x;
    SILHOUETTE_ASSIGN_OR_RETURN(m.point, calibration.Triangulate(left[i].point, right[j].point));
    matches.push_back(m);
  }
  if (!matches.empty()) return matches;

  // Nothing matched on its row: if features would match at other rows, the rows are off.
  std::vector<double> offsets;
  for (const CurveFeature& l : left) {
    for (const CurveFeature& r : right) {
      double cost = 0;
      if (off_row_cost(l, r, &cost)) offsets.push_back(r.point.y - l.point.y);
    }
  }
  if (!offsets.empty()) {
    std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
    std::ostringstream s;
    s << unrectified << "no curve feature matches on its row, while " << offsets.size()
      << " left/right pairs would match at a median row offset of " << offsets[offsets.size() / 2]
      << " px";
    return Status::FailedPrecondition(s.str());
  }
  return matches;
}

}  // namespace silhouette
