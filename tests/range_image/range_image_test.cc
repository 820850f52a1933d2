#include "silhouette/range_image/range_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace silhouette {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d At(double azimuth_deg, double elevation_deg, double range_m) {
  const double a = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  return range_m *
         Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

SphericalProjection FrontImage() {
  SphericalProjection p;
  p.azimuth_max_rad = 45 * kDeg;
  p.elevation_max_rad = 30 * kDeg;
  p.rad_per_px = 0.25 * kDeg;
  p.width = 360;
  p.height = 240;
  return p;
}

TEST(SphericalProjectionTest, LeftIsLargestAzimuthTopIsHighestElevation) {
  const SphericalProjection p = FrontImage();
  const Eigen::Vector2d centre = p.Project(At(0, 0, 5));
  EXPECT_NEAR(centre.x(), 180.0, 1e-9);
  EXPECT_NEAR(centre.y(), 120.0, 1e-9);
  const Eigen::Vector2d left_up = p.Project(At(40, 20, 2));
  EXPECT_NEAR(left_up.x(), 20.0, 1e-9);  // 5 deg right of the left edge
  EXPECT_NEAR(left_up.y(), 40.0, 1e-9);  // 10 deg under the top edge
  // Range does not matter.
  EXPECT_NEAR((p.Project(At(-12.3, -4.5, 1)) - p.Project(At(-12.3, -4.5, 17))).norm(), 0, 1e-9);
}

TEST(SphericalProjectionTest, PointsOutsideTheImageStayOnTheirSide) {
  const SphericalProjection p = FrontImage();
  EXPECT_NEAR(p.Project(At(46, 0, 3)).x(), -4.0, 1e-9);
  EXPECT_NEAR(p.Project(At(-46, 0, 3)).x(), 364.0, 1e-9);
}

TEST(SphericalProjectionTest, FullTurnWrapsAcrossTheBack) {
  SphericalProjection p;
  p.azimuth_max_rad = std::numbers::pi;
  p.elevation_max_rad = 10 * kDeg;
  p.rad_per_px = 0.25 * kDeg;
  p.width = 1440;
  p.height = 80;
  EXPECT_NEAR(p.Project(At(179, 0, 3)).x(), 4.0, 1e-9);
  EXPECT_NEAR(p.Project(At(-179, 0, 3)).x(), 1436.0, 1e-9);
  EXPECT_NEAR(p.Project(At(0, 0, 3)).x(), 720.0, 1e-9);
}

TEST(SphericalProjectionTest, EmptyProjectionGivesNoNaN) {
  const Eigen::Vector2d px = SphericalProjection().Project(At(10, 10, 3));
  EXPECT_TRUE(px.allFinite());
}

}  // namespace
}  // namespace silhouette
