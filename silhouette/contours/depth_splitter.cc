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
  if (!(enable_from_pixels_per_degree >= 0 && std::isfinite(enable_from_pixels_per_degree))) {
    return Status::InvalidArgument("enable_from_pixels_per_degree: must be finite and >= 0, got " +
                                   std::to_string(enable_from_pixels_per_degree));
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
  std::vector<double> horizontal(rows, INFINITY), diagonal(rows, INFINITY);
  if (params_.enabled) {
    for (int r = 0; r < rows; ++r) {
      const double elevation = proj.elevation_max_rad - (r + 0.5) * proj.rad_per_px;
      const double alpha =
          2.0 * std::asin(std::abs(std::cos(elevation)) * std::sin(proj.rad_per_px / 2.0));
      // At the poles columns meet: treat them as the vertical step.
      horizontal[r] = alpha > 0 ? JoinFactor(alpha, min_angle) : vertical;
      // Diagonal neighbours are judged at the smaller axis step: their longer baseline
      // would let a step that the axis neighbours cut pass round its corner.
      diagonal[r] = std::min(horizontal[r], vertical);
    }
  }

  RegionParts out;
  out.label = cv::Mat1i::zeros(rows, cols);
  // Flat indices over the inputs (a view's images are continuous; a clone otherwise).
  const cv::Mat1f range = image.range_m.isContinuous() ? image.range_m : image.range_m.clone();
  const cv::Mat1b on = binary.isContinuous() ? binary : binary.clone();
  const float* d = range[0];
  const uint8_t* is_on = on[0];
  // Usable: on, with a positive finite range.
  const auto usable = [&](int j) { return is_on[j] != 0 && d[j] > 0 && std::isfinite(d[j]); };
  int* label = out.label[0];
  const double step = params_.min_step_m;
  const int n = rows * cols;
  // One allocation for the search (each pixel is pushed at most once): a stack grown by
  // doubling left the allocator returning and re-faulting pages, which slowed the whole
  // cascade around this stage (segmentation_bench BM_Cascade).
  std::vector<int> stack;
  stack.reserve(static_cast<size_t>(n));
  for (int seed = 0; seed < n; ++seed) {
    if (label[seed] != 0 || !usable(seed)) continue;
    const int part = ++out.count;
    label[seed] = part;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int r = i / cols, c = i - r * cols;
      const auto visit = [&](int j, double factor) {
        if (label[j] != 0 || !usable(j) || !Joined(d[i], d[j], factor, step)) return;
        label[j] = part;
        stack.push_back(j);
      };
      if (c > 0) visit(i - 1, horizontal[r]);
      if (c + 1 < cols) visit(i + 1, horizontal[r]);
      if (r > 0) {
        visit(i - cols, vertical);
        if (c > 0) visit(i - cols - 1, diagonal[r]);
        if (c + 1 < cols) visit(i - cols + 1, diagonal[r]);
      }
      if (r + 1 < rows) {
        visit(i + cols, vertical);
        if (c > 0) visit(i + cols - 1, diagonal[r]);
        if (c + 1 < cols) visit(i + cols + 1, diagonal[r]);
      }
    }
  }
  return out;
}

}  // namespace silhouette
