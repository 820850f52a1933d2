#include "silhouette/range_image/sensor_resolution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "silhouette/range_image/range_image_renderer.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureGrid;
using testing::MakeFixtureScan;

constexpr double kDeg = std::numbers::pi / 180.0;

// The fixture's wall, floor and box seen through a grid of `step_h` x `step_v` degrees.
testing::FixtureScan GridOf(double step_h_deg, double step_v_deg) {
  FixtureGrid g;
  g.width = static_cast<int>(std::lround(60.0 / step_h_deg)) + 1;
  g.height = static_cast<int>(std::lround(40.0 / step_v_deg)) + 1;
  return MakeFixtureScan(testing::WallFloorBoxScene(), g);
}

TEST(SensorResolutionTest, MediansAreTheGridSteps) {
  const testing::FixtureScan f = GridOf(0.5, 0.25);
  const AngularSteps s = MedianAngularSteps(f.scan);
  // Columns are 0.5 deg of azimuth apart, so the angle between them is 0.5 deg times the
  // cosine of the elevation (|el| <= 20 deg: at most 3 % less); rows exactly 0.25 deg.
  EXPECT_NEAR(s.horizontal_rad / kDeg, 0.5, 0.015);
  EXPECT_NEAR(s.vertical_rad / kDeg, 0.25, 1e-6);
  EXPECT_GE(s.horizontal_pairs, AngularSteps::kMinPairs);
  EXPECT_NEAR(s.cell_side_rad(), std::sqrt(s.horizontal_rad * s.vertical_rad), 1e-12);
}

TEST(SensorResolutionTest, TooFewPairsGiveNoStep) {
  Scan scan;
  scan.width = 3;
  scan.height = 1;
  scan.points = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(1, 0.01f, 0),
                 Eigen::Vector3f(1, 0.02f, 0)};
  scan.valid = {1, 1, 1};
  const AngularSteps s = MedianAngularSteps(scan);
  EXPECT_EQ(s.horizontal_pairs, 2);
  EXPECT_EQ(s.vertical_pairs, 0);
  EXPECT_EQ(s.cell_side_rad(), 0.0);
}

TEST(SensorResolutionTest, RendererFollowsTheSensorAboveItsLeastResolution) {
  RangeImageRenderer::Params p;
  const RangeImageRenderer renderer(p);
  // A depth-camera-like grid of 0.1 deg: 10 px/deg, and the image spans the same angles.
  const testing::FixtureScan fine = GridOf(0.1, 0.1);
  EXPECT_NEAR(renderer.PixelsPerDegree(fine.scan), 10.0, 0.2);
  Result<RangeImage> image = renderer.Render(fine.scan, fine.labels);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_NEAR(image->projection.rad_per_px, 1.0 / renderer.PixelsPerDegree(fine.scan) * kDeg,
              1e-12);
  EXPECT_NEAR(image->projection.width, 60 * 10, 20);
  // A 3DLS-like grid (0.5 x 0.25 deg, ~2.8 px/deg) stays at pixels_per_degree.
  EXPECT_DOUBLE_EQ(renderer.PixelsPerDegree(GridOf(0.5, 0.25).scan), p.pixels_per_degree);
  // Off: exactly pixels_per_degree; capped by max_pixels_per_degree.
  RangeImageRenderer::Params fixed = p;
  fixed.resolution_from_sensor = false;
  EXPECT_DOUBLE_EQ(RangeImageRenderer(fixed).PixelsPerDegree(fine.scan), p.pixels_per_degree);
  RangeImageRenderer::Params capped = p;
  capped.max_pixels_per_degree = 6;
  EXPECT_DOUBLE_EQ(RangeImageRenderer(capped).PixelsPerDegree(fine.scan), 6.0);
  RangeImageRenderer::Params doubled = p;
  doubled.sensor_oversampling = 2;
  EXPECT_NEAR(RangeImageRenderer(doubled).PixelsPerDegree(fine.scan), 20.0, 0.4);
}

TEST(SensorResolutionTest, ValidateNamesTheNewFields) {
  RangeImageRenderer::Params p;
  p.sensor_oversampling = 0;
  EXPECT_EQ(p.Validate().message().rfind("sensor_oversampling", 0), 0u);
  p = {};
  p.max_pixels_per_degree = 3;  // below pixels_per_degree
  EXPECT_EQ(p.Validate().message().rfind("max_pixels_per_degree", 0), 0u);
}

}  // namespace
}  // namespace silhouette
