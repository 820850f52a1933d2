#include "silhouette/range_image/range_image.h"

#include <cmath>
#include <numbers>

namespace silhouette {

// Pixel (c, r) covers [c, c+1) x [r, r+1), so its centre is (c + 0.5, r + 0.5).
// The azimuth difference to the left edge is wrapped into the full turn centred on the
// image centre: a point just left of the image gets a small negative x rather than one
// a full turn to the right, and a 360 deg image is continuous across its two edges.
Eigen::Vector2d SphericalProjection::Project(const Eigen::Vector3d& p_view) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (!(rad_per_px > 0)) return {-1.0, -1.0};  // no image: outside of any pixel, not NaN
  const double azimuth = std::atan2(p_view.y(), p_view.x());
  const double elevation = std::atan2(p_view.z(), std::hypot(p_view.x(), p_view.y()));
  const double turn_px = kTwoPi / rad_per_px;
  const double low_px = 0.5 * width - 0.5 * turn_px;
  double x = (azimuth_max_rad - azimuth) / rad_per_px;
  x = low_px + std::fmod(std::fmod(x - low_px, turn_px) + turn_px, turn_px);
  const double y = (elevation_max_rad - elevation) / rad_per_px;
  return {x, y};
}

}  // namespace silhouette
