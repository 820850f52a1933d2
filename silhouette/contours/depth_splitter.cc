#include "silhouette/contours/depth_splitter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace silhouette {
namespace {

// beta > min_angle for ranges d1 >= d2 of beams alpha apart, beta = atan2(d2 sin alpha,
// d1 - d2 cos alpha), holds exactly when d1 < d2 (cos alpha + sin alpha / tan min_angle)
// (for min_angle below 90 deg a negative denominator means beta > 90 deg, which the
// inequality includes): one multiplication per pixel pair instead of an atan2.
double JoinFactor(double alpha_rad, double min_angle_rad) {
  return std::cos(alpha_rad) + std::sin(alpha_rad) / std::tan(min_angle_rad);
}

bool Joined(float a, float b, double factor, double min_step_m) {
  const double near = std::min(a, b), far = std::max(a, b);
  return far - near < min_step_m || far < near * factor;
}

}  // namespace

Status DepthSplitter::Params::Validate() const {
  const double deg = min_angle.degrees();
  if (!(deg > 0 && deg < 90)) {
    return Status::InvalidArgument("min_angle: must lie in (0, 90) deg, got " +
                                   std::to_string(deg) + " deg");
  }
  if (!(min_step_m >= 0 && std::isfinite(min_step_m))) {
    return Status::InvalidArgument("min_step_m: must be finite and >= 0, got " +
                                   std::to_string(min_step_m));
  }
  return Status::Ok();
}

Result<RegionParts> DepthSplitter::Split(const RangeImage& image, const cv::Mat1b& binary) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (binary.empty()) return Status::InvalidArgument("binary: empty");
  if (image.range_m.size() != binary.size()) {
    return Status::InvalidArgument("image.range_m: size differs from the binary image's");
  }
  const SphericalProjection& proj = image.projection;
  if (!(proj.rad_per_px > 0 && std::isfinite(proj.rad_per_px))) {
    return Status::InvalidArgument("image.projection.rad_per_px: must be finite and > 0");
  }
  const int rows = binary.rows, cols = binary.cols;
  const double min_angle = params_.min_angle.radians();
  // Vertical neighbours are one pixel of elevation apart; horizontal ones one pixel of
  // azimuth at their row's elevation, an angle of 2 asin(cos(elevation) sin(step / 2)).
  const double vertical = params_.enabled ? JoinFactor(proj.rad_per_px, min_angle) : INFINITY;
  std::vector<double> horizontal(rows, INFINITY);
  if (params_.enabled) {
    for (int r = 0; r < rows; ++r) {
      const double elevation = proj.elevation_max_rad - (r + 0.5) * proj.rad_per_px;
      const double alpha =
          2.0 * std::asin(std::abs(std::cos(elevation)) * std::sin(proj.rad_per_px / 2.0));
      // At the poles columns meet: treat them as the vertical step.
      horizontal[r] = alpha > 0 ? JoinFactor(alpha, min_angle) : vertical;
    }
  }

  RegionParts out;
  out.label = cv::Mat1i::zeros(rows, cols);
  const auto usable = [&](int r, int c) {
    const float d = image.range_m(r, c);
    return binary(r, c) != 0 && d > 0 && std::isfinite(d);
  };
  std::vector<cv::Point> stack;
  for (int r0 = 0; r0 < rows; ++r0) {
    for (int c0 = 0; c0 < cols; ++c0) {
      if (out.label(r0, c0) != 0 || !usable(r0, c0)) continue;
      const int part = ++out.count;
      out.label(r0, c0) = part;
      stack.assign(1, cv::Point(c0, r0));
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        const float d = image.range_m(p.y, p.x);
        const auto visit = [&](int r, int c, double factor) {
          if (r < 0 || r >= rows || c < 0 || c >= cols) return;
          if (out.label(r, c) != 0 || !usable(r, c)) return;
          if (!Joined(d, image.range_m(r, c), factor, params_.min_step_m)) return;
          out.label(r, c) = part;
          stack.emplace_back(c, r);
        };
        visit(p.y, p.x - 1, horizontal[p.y]);
        visit(p.y, p.x + 1, horizontal[p.y]);
        visit(p.y - 1, p.x, vertical);
        visit(p.y + 1, p.x, vertical);
      }
    }
  }
  return out;
}

}  // namespace silhouette
