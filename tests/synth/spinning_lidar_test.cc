// SyntheticScanner's spinning-lidar geometry (Geometry::kSpinningLidar, Params::Hdl64e()):
// one row per beam at the table's elevation, one column per firing over a full turn, and
// a target at a known azimuth and elevation in the cell that geometry predicts.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

double ElevationDeg(const Eigen::Vector3d& d) {
  return Radians(std::atan2(d.z(), d.head<2>().norm())).degrees();
}
double AzimuthDeg(const Eigen::Vector3d& d) { return Radians(std::atan2(d.y(), d.x())).degrees(); }

TEST(SpinningLidarTest, Hdl64eHas64RisingBeamsInTwoBlocks) {
  const SyntheticScanner::Params p = SyntheticScanner::Params::Hdl64e();
  ASSERT_TRUE(p.Validate().ok()) << p.Validate().ToString();
  EXPECT_EQ(p.geometry, SyntheticScanner::Geometry::kSpinningLidar);
  ASSERT_EQ(p.lines, 64);
  ASSERT_EQ(p.row_elevations.size(), 64u);
  EXPECT_EQ(p.points_per_line, 2048);
  EXPECT_DOUBLE_EQ(p.horizontal_fov.degrees(), 360.0);
  EXPECT_NEAR(p.row_elevations.front().degrees(), -24.33, 1e-9);
  EXPECT_NEAR(p.row_elevations.back().degrees(), 2.0, 1e-9);
  for (int r = 1; r < 64; ++r) {
    const double step = p.row_elevations[r].degrees() - p.row_elevations[r - 1].degrees();
    EXPECT_GT(step, 0) << r;
    // Lower block 1/2 deg, upper block 1/3 deg; between the blocks (-8.83 to -8.33
    // deg) about 1/2 deg.
    if (r == 32) {
      EXPECT_NEAR(step, 0.5, 0.01);
    } else {
      EXPECT_NEAR(step, r < 32 ? 0.5 : 1.0 / 3.0, 1e-9) << r;
    }
  }
  EXPECT_GE(p.max_range_m, 100.0);
  EXPECT_LE(p.max_range_m, 120.0);
}

TEST(SpinningLidarTest, RaysAreTheTablesElevationsAndCellCentredAzimuths) {
  const SyntheticScanner::Params p = SyntheticScanner::Params::Hdl64e();
  const SyntheticScanner scanner(p);
  const double step = 360.0 / p.points_per_line;
  for (int row : {0, 31, 32, 63}) {
    for (int col : {0, 1, 1023, 1024, 2047}) {
      const Eigen::Vector3d d = scanner.RayDirection(row, col);
      EXPECT_NEAR(d.norm(), 1.0, 1e-12);
      EXPECT_NEAR(ElevationDeg(d), p.row_elevations[row].degrees(), 1e-9) << row << "," << col;
      EXPECT_NEAR(AzimuthDeg(d), -180.0 + (col + 0.5) * step, 1e-9) << row << "," << col;
    }
  }
  // A full turn repeats no column: the last and the first are one step apart across the
  // seam at -180/180 deg.
  EXPECT_NEAR(
      AzimuthDeg(scanner.RayDirection(40, 0)) + 360.0 - AzimuthDeg(scanner.RayDirection(40, 2047)),
      step, 1e-9);
}

TEST(SpinningLidarTest, ATargetAtAKnownAzimuthAndElevationLandsInItsCell) {
  SyntheticScanner::Params p = SyntheticScanner::Params::Hdl64e();
  p.range_noise_sigma_m = 0;
  const SyntheticScanner scanner(p);
  const int row = 40, col = 1500;
  const double range = 10.0;
  const Eigen::Vector3d dir = scanner.RayDirection(row, col);
  Pose pose;
  pose.position = Eigen::Vector3d(0, 0, 1.73);
  SyntheticScene scene;  // flat floor at z = 0
  // A 2.5 cm ball on that ray: 0.14 deg seen from 10 m, less than half a beam spacing
  // (1/3 deg) and within a firing step (0.176 deg) of the ray.
  scene.objects.push_back({"target", {Sphere{pose.position + range * dir, 0.025}}});
  Result<SyntheticScan> scan = scanner.Capture(scene, pose, 1);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->scan.height, 64);
  ASSERT_EQ(scan->scan.width, 2048);
  const int hit = scan->scan.Index(row, col);
  ASSERT_EQ(scan->kind[hit], SurfaceKind::kObject);
  EXPECT_EQ(scan->instance[hit], 1);
  EXPECT_NEAR(scan->scan.points[hit].cast<double>().norm(), range - 0.025, 1e-4);
  int object_cells = 0;
  for (int i = 0; i < scan->scan.size(); ++i) {
    if (scan->kind[i] != SurfaceKind::kObject) continue;
    ++object_cells;
    EXPECT_EQ(i / scan->scan.width, row) << "cell " << i;
    EXPECT_LE(std::abs(i % scan->scan.width - col), 1) << "cell " << i;
  }
  EXPECT_GE(object_cells, 1);
  // Beams below the horizon reach the floor; the top beams (up to +2 deg) see nothing.
  EXPECT_EQ(scan->kind[scan->scan.Index(0, 0)], SurfaceKind::kFloor);
  EXPECT_FALSE(scan->scan.IsValid(scan->scan.Index(63, 0)));
  // The lowest beam meets the floor where 1.73 m / tan(24.33 deg) says.
  const Eigen::Vector3f floor = scan->scan.points[scan->scan.Index(0, 0)];
  EXPECT_NEAR(floor.head<2>().norm(), 1.73 / std::tan(24.33 * kPi / 180), 0.01);
}

TEST(SpinningLidarTest, RowElevationsAreValidated) {
  SyntheticScanner::Params p = SyntheticScanner::Params::Hdl64e();
  p.lines = 63;
  Status st = p.Validate();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("row_elevations"), std::string::npos) << st.message();
  p = SyntheticScanner::Params::Hdl64e();
  std::swap(p.row_elevations[10], p.row_elevations[11]);
  st = p.Validate();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("row_elevations[11]"), std::string::npos) << st.message();
  p = SyntheticScanner::Params::Hdl64e();
  p.row_elevations.back() = Degrees(95);
  EXPECT_EQ(p.Validate().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
