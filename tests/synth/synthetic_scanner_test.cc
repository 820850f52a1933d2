#include "silhouette/synth/synthetic_scanner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/testing/scanner_fixtures.h"

namespace silhouette {
namespace {

using testing::ExactScannerParams;
using testing::ExpectedRay;

constexpr double kPi = std::numbers::pi;

Eigen::Vector3d World(const Scan& scan, int i) {
  return scan.pose.ToIsometry() * scan.points[i].cast<double>();
}

TEST(SyntheticScannerParamsTest, ValidateNamesTheBadField) {
  EXPECT_TRUE(SyntheticScanner::Params{}.Validate().ok());
  auto message = [](auto mutate) {
    SyntheticScanner::Params p;
    mutate(p);
    Status st = p.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    return st.message();
  };
  EXPECT_NE(message([](auto& p) { p.points_per_line = 1; }).find("points_per_line"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.lines = 0; }).find("lines"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.horizontal_fov = Degrees(0); }).find("horizontal_fov"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.min_elevation = Degrees(70); }).find("elevation"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.max_elevation = Degrees(95); }).find("elevation"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.range_noise_sigma_m = -1; }).find("range_noise_sigma_m"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.max_range_m = 0; }).find("max_range_m"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.dropout_probability = 1.5; }).find("dropout_probability"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.range_noise_per_m = -0.1; }).find("range_noise_per_m"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.mixed_pixel_max_share = 2; }).find("mixed_pixel_max_share"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.mixed_pixel_min_jump_m = -1; }).find("mixed_pixel_min_jump_m"),
            std::string::npos);
}

TEST(SyntheticScannerTest, RaysFollowTheSweepGrid) {
  const SyntheticScanner::Params p = ExactScannerParams(361, 500);
  const SyntheticScanner scanner(p);
  for (int row : {0, 1, 250, 499}) {
    for (int col : {0, 90, 180, 360}) {
      const Eigen::Vector3d d = scanner.RayDirection(row, col);
      EXPECT_NEAR(d.norm(), 1.0, 1e-12);
      EXPECT_LT((d - ExpectedRay(p, row, col)).norm(), 1e-12) << row << "," << col;
    }
  }
  // Column 0 looks right (-y), the last left (+y); row 0 is the lowest elevation.
  EXPECT_NEAR(scanner.RayDirection(250, 0).y(), -std::cos(scanner.RayDirection(250, 0).z()), 1e-3);
  EXPECT_NEAR(std::asin(scanner.RayDirection(0, 180).z()), -kPi / 3, 1e-12);
  EXPECT_NEAR(std::asin(scanner.RayDirection(499, 180).z()), kPi / 3, 1e-12);
}

// The depth camera: a pinhole of square pixels, f = 525 px for 640 columns (62.7 deg).
TEST(SyntheticScannerTest, PinholeRaysFollowTheImagePlane) {
  SyntheticScanner::Params p = SyntheticScanner::Params::DepthCamera();
  ASSERT_TRUE(p.Validate().ok());
  EXPECT_EQ(p.points_per_line, 640);
  EXPECT_EQ(p.lines, 480);
  const SyntheticScanner scanner(p);
  const double f = 525.0;
  for (int row : {0, 100, 239, 479}) {
    for (int col : {0, 200, 320, 639}) {
      const Eigen::Vector3d d = scanner.RayDirection(row, col);
      const Eigen::Vector3d expected =
          Eigen::Vector3d(1.0, (col + 0.5 - 320) / f, (row + 0.5 - 240) / f).normalized();
      EXPECT_LT((d - expected).norm(), 1e-9) << row << "," << col;
    }
  }
  // Column 0 looks right (-y), row 0 down; the field of view is 2 atan(320 / 525).
  EXPECT_LT(scanner.RayDirection(240, 0).y(), 0);
  EXPECT_LT(scanner.RayDirection(0, 320).z(), 0);
  const Eigen::Vector3d left = scanner.RayDirection(240, 0), right = scanner.RayDirection(240, 639);
  EXPECT_NEAR(std::acos(left.dot(right)), 2 * std::atan(319.5 / f), 1e-6);  // row 240 is 0.5 px up
  p.horizontal_fov = Degrees(175);
  EXPECT_NE(p.Validate().message().find("horizontal_fov"), std::string::npos);
}

// A wall faced square-on lies at one depth (x) in every pixel, not at one range.
TEST(SyntheticScannerTest, PinholeSeesAWallAtOneDepth) {
  SyntheticScene scene;
  scene.objects.push_back(
      {"wall", {OrientedBox{{3.05, 0.0, 1.5}, {0.05, 5.0, 1.5}, Eigen::Quaterniond::Identity()}}});
  SyntheticScanner::Params p = SyntheticScanner::Params::DepthCamera();
  p.range_noise_sigma_m = 0;
  p.range_noise_per_m = 0;
  p.dropout_probability = 0;
  p.mixed_pixel_max_share = 0;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 1.0, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  int on_wall = 0;
  for (int i = 0; i < s->scan.size(); ++i) {
    if (s->kind[i] != SurfaceKind::kObject) continue;
    EXPECT_NEAR(s->scan.points[i].x(), 3.0, 1e-4) << i;
    ++on_wall;
  }
  EXPECT_GT(on_wall, 640 * 200);  // the upper image, above the floor's horizon
}

TEST(SyntheticScannerTest, NoddingGeometryTiltsTheFan) {
  SyntheticScanner::Params p = ExactScannerParams(181, 250);
  p.geometry = SyntheticScanner::Geometry::kNoddingLine;
  const SyntheticScanner scanner(p);
  // The centre column is the same as in the sweep grid; elsewhere y = sin(beta) for every
  // tilt, i.e. the columns are cones about the tilt axis.
  const SyntheticScanner grid(ExactScannerParams(181, 250));
  for (int row : {0, 100, 249}) {
    EXPECT_LT((scanner.RayDirection(row, 90) - grid.RayDirection(row, 90)).norm(), 1e-12);
    EXPECT_NEAR(scanner.RayDirection(row, 30).y(), std::sin(-kPi / 2 + kPi * 30 / 180), 1e-12);
    EXPECT_NEAR(scanner.RayDirection(row, 30).norm(), 1.0, 1e-12);
  }
}

TEST(SyntheticScannerTest, FlatFloorRangesAreAnalytic) {
  SyntheticScene scene;  // the floor z = 0 only
  const double h = 0.8;
  for (double pitch_deg : {0.0, 20.0}) {
    const SyntheticScanner::Params p = ExactScannerParams();
    const SyntheticScanner scanner(p);
    const Pose pose =
        ScannerPoseOnFloor(scene.floor, {1.0, 2.0}, h, Degrees(30), Degrees(pitch_deg));
    Result<SyntheticScan> s = scanner.Capture(scene, pose, 7);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ASSERT_TRUE(s->scan.Validate().ok());
    const Eigen::Matrix3d rot = pose.orientation.toRotationMatrix();
    int hits = 0;
    for (int row = 0; row < p.lines; ++row) {
      for (int col = 0; col < p.points_per_line; ++col) {
        const int i = s->scan.Index(row, col);
        const double dz = (rot * ExpectedRay(p, row, col)).z();
        const double t = dz < 0 ? h / -dz : 1e300;
        if (t > p.max_range_m) {
          EXPECT_FALSE(s->scan.IsValid(i));
          EXPECT_EQ(s->kind[i], SurfaceKind::kNone);
          continue;
        }
        ASSERT_TRUE(s->scan.IsValid(i)) << row << "," << col;
        EXPECT_NEAR(s->scan.points[i].cast<double>().norm(), t, 1e-5 * t);
        EXPECT_EQ(s->kind[i], SurfaceKind::kFloor);
        EXPECT_EQ(s->instance[i], 0);
        ++hits;
      }
    }
    EXPECT_GT(hits, p.points_per_line * p.lines / 3);
  }
}

TEST(SyntheticScannerTest, TiltedFloorRangesAreAnalytic) {
  SyntheticScene scene;
  const Eigen::Vector3d n = Eigen::Vector3d(std::sin(0.15), 0.05, 1.0).normalized();
  scene.floor.normal = n;
  scene.floor.point = Eigen::Vector3d(0.5, 0.0, -0.1);
  const SyntheticScanner::Params p = ExactScannerParams();
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.6, Degrees(0));
  EXPECT_NEAR(pose.position.z(), scene.floor.HeightAt(0, 0) + 0.6, 1e-12);
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  int checked = 0;
  for (int i = 0; i < s->scan.size(); ++i) {
    if (!s->scan.IsValid(i)) continue;
    const Eigen::Vector3d d = s->scan.points[i].cast<double>().normalized();
    const double t = n.dot(scene.floor.point - pose.position) / n.dot(d);
    EXPECT_NEAR(s->scan.points[i].cast<double>().norm(), t, 1e-5 * t);
    EXPECT_LT((s->normal[i].cast<double>() - n).norm(), 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 10000);
}

TEST(SyntheticScannerTest, BoxFaceRangesAreAnalytic) {
  SyntheticScene scene;
  SceneObject box{
      "box", {OrientedBox{{3.25, 0.0, 0.5}, {0.25, 1.0, 0.5}, Eigen::Quaterniond::Identity()}}};
  scene.objects.push_back(box);
  const SyntheticScanner::Params p = ExactScannerParams(361, 500);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.6, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->instance_class.size(), 2u);
  EXPECT_EQ(s->instance_class[1], "box");
  int face = 0;
  for (int row = 0; row < p.lines; ++row) {
    for (int col = 0; col < p.points_per_line; ++col) {
      const int i = s->scan.Index(row, col);
      const Eigen::Vector3d d = ExpectedRay(p, row, col);
      if (d.x() <= 0) continue;
      // Where the ray meets the front face x = 3 inside its rectangle, that is the hit.
      const double t = 3.0 / d.x();
      const Eigen::Vector3d q = pose.position + t * d;
      if (std::abs(q.y()) > 0.999 || q.z() < 0.001 || q.z() > 0.999) continue;
      ASSERT_TRUE(s->scan.IsValid(i));
      EXPECT_EQ(s->kind[i], SurfaceKind::kObject);
      EXPECT_EQ(s->instance[i], 1);
      EXPECT_NEAR(s->scan.points[i].cast<double>().norm(), t, 1e-5);
      EXPECT_LT((s->normal[i] - Eigen::Vector3f(-1, 0, 0)).norm(), 1e-6);
      ++face;
    }
  }
  EXPECT_GT(face, 1000);
}

TEST(SyntheticScannerTest, UnevenFloorHitsAreTheFirstCrossingOfTheSurface) {
  SyntheticScene scene;
  scene.floor.undulations.push_back({{2 * kPi / 1.5, 0.7}, 0.03, 0.3});
  scene.floor.undulations.push_back({{-1.0, 2 * kPi / 0.8}, 0.01, 1.1});
  const SyntheticScanner::Params p = ExactScannerParams(181, 250);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(10));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  int checked = 0;
  for (int i = 0; i < s->scan.size(); ++i) {
    if (!s->scan.IsValid(i)) continue;
    const Eigen::Vector3d q = World(s->scan, i);
    EXPECT_NEAR(q.z(), scene.floor.HeightAt(q.x(), q.y()), 1e-5);
    // Every sample of the ray before the hit is above the surface.
    for (int k = 1; k < 200; ++k) {
      const Eigen::Vector3d m = pose.position + (q - pose.position) * (k / 200.0 - 1e-4);
      ASSERT_GT(m.z(), scene.floor.HeightAt(m.x(), m.y())) << "cell " << i;
    }
    ++checked;
  }
  EXPECT_GT(checked, 10000);
}

TEST(SyntheticScannerTest, CurvedPrimitivesPointsLieOnTheirSurfaces) {
  SyntheticScene scene;
  const Eigen::Vector3d c(3.0, -1.0, 0.6);
  const Capsule cap{{3.0, 1.0, 0.2}, {3.3, 1.2, 1.4}, 0.15};
  const VerticalCylinder cyl{{4.0, 0.0, 0.0}, 0.3, 1.1};
  scene.objects.push_back({"ball", {Sphere{c, 0.4}}});
  scene.objects.push_back({"limb", {cap}});
  scene.objects.push_back({"post", {cyl}});
  const SyntheticScanner::Params p = ExactScannerParams(361, 500);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.7, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < s->scan.size(); ++i) {
    if (!s->scan.IsValid(i) || s->kind[i] != SurfaceKind::kObject) continue;
    const Eigen::Vector3d q = World(s->scan, i);
    const int id = s->instance[i];
    ASSERT_GE(id, 1);
    ASSERT_LE(id, 3);
    ++seen[id];
    const Eigen::Vector3d n = s->normal[i].cast<double>();
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);
    EXPECT_LT(n.dot(q - pose.position), 0.0);  // faces the scanner
    if (id == 1) {
      EXPECT_NEAR((q - c).norm(), 0.4, 1e-5);
      EXPECT_LT((n - (q - c).normalized()).norm(), 1e-4);
    }
    if (id == 2) {
      const Eigen::Vector3d ab = cap.b - cap.a;
      const double u = std::clamp((q - cap.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      EXPECT_NEAR((q - (cap.a + u * ab)).norm(), 0.15, 1e-5);
    }
    if (id == 3) {
      const double radial = std::hypot(q.x() - 4.0, q.y());
      const bool side = std::abs(radial - 0.3) < 1e-5 && q.z() > -1e-5 && q.z() < 1.1 + 1e-5;
      const bool top = std::abs(q.z() - 1.1) < 1e-5 && radial < 0.3 + 1e-5;
      EXPECT_TRUE(side || top) << q.transpose();
      if (top && !side) {
        EXPECT_GT(n.z(), 0.999);
      }
      if (side && !top) {
        EXPECT_LT(std::abs(n.z()), 1e-4);
      }
    }
  }
  EXPECT_GT(seen[1], 200);
  EXPECT_GT(seen[2], 100);
  EXPECT_GT(seen[3], 200);
}

TEST(SyntheticScannerTest, RoomGivesWallsAndCeiling) {
  SyntheticScene scene;
  scene.walls = SceneWalls{{2.0, 0.5}, {8.0, 6.0}, Degrees(10), 2.5};
  scene.ceiling = SceneCeiling{2.5, Eigen::Vector3d::UnitZ()};
  const SyntheticScanner::Params p = ExactScannerParams(181, 250);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  const double c = std::cos(kPi / 18), sn = std::sin(kPi / 18);
  int walls = 0, ceiling = 0;
  for (int i = 0; i < s->scan.size(); ++i) {
    // Inside a closed room every ray returns.
    ASSERT_TRUE(s->scan.IsValid(i));
    const Eigen::Vector3d q = World(s->scan, i);
    if (s->kind[i] == SurfaceKind::kWall) {
      const double lx = c * (q.x() - 2.0) + sn * (q.y() - 0.5);
      const double ly = -sn * (q.x() - 2.0) + c * (q.y() - 0.5);
      EXPECT_NEAR(std::max(std::abs(lx) / 4.0, std::abs(ly) / 3.0), 1.0, 1e-5);
      EXPECT_LT(std::abs(s->normal[i].z()), 1e-6);
      EXPECT_LE(q.z(), 2.5 + 1e-6);
      EXPECT_GE(q.z(), -1e-6);
      ++walls;
    } else if (s->kind[i] == SurfaceKind::kCeiling) {
      EXPECT_NEAR(q.z(), 2.5, 1e-5);
      EXPECT_NEAR(s->normal[i].z(), -1.0, 1e-6);
      ++ceiling;
    } else {
      EXPECT_EQ(s->kind[i], SurfaceKind::kFloor);
    }
  }
  EXPECT_GT(walls, 1000);
  EXPECT_GT(ceiling, 1000);
}

TEST(SyntheticScannerTest, SameSeedSameScanOtherSeedOtherNoise) {
  SyntheticScene scene;
  SyntheticScanner::Params p = ExactScannerParams(181, 250);
  p.range_noise_sigma_m = 0.01;
  p.dropout_probability = 0.1;
  const SyntheticScanner scanner(p);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  Result<SyntheticScan> a = scanner.Capture(scene, pose, 42);
  Result<SyntheticScan> b = scanner.Capture(scene, pose, 42);
  Result<SyntheticScan> c = scanner.Capture(scene, pose, 43);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->scan.valid, b->scan.valid);
  int differ = 0;
  for (int i = 0; i < a->scan.size(); ++i) {
    if (!a->scan.IsValid(i)) continue;
    EXPECT_EQ(a->scan.points[i], b->scan.points[i]);
    differ += !c->scan.IsValid(i) || c->scan.points[i] != a->scan.points[i];
  }
  EXPECT_GT(differ, a->scan.CountValid() / 2);
}

TEST(SyntheticScannerTest, NoiseAndDropoutHaveTheirStatistics) {
  SyntheticScene scene;
  SyntheticScanner::Params p = ExactScannerParams(361, 500);
  p.range_noise_sigma_m = 0.01;
  p.dropout_probability = 0.25;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 5);
  ASSERT_TRUE(s.ok());
  double sum = 0, sum2 = 0;
  int n = 0, would_hit = 0;
  for (int row = 0; row < p.lines; ++row) {
    for (int col = 0; col < p.points_per_line; ++col) {
      const Eigen::Vector3d d = ExpectedRay(p, row, col);
      if (d.z() >= -1e-3 || 0.5 / -d.z() > p.max_range_m) continue;
      ++would_hit;
      const int i = s->scan.Index(row, col);
      if (!s->scan.IsValid(i)) continue;
      const double e = s->scan.points[i].cast<double>().norm() - 0.5 / -d.z();
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5e-4);
  EXPECT_NEAR(sd, 0.01, 5e-4);
  EXPECT_NEAR(1.0 - static_cast<double>(n) / would_hit, 0.25, 0.01);
}

TEST(SyntheticScannerTest, NoiseGrowsWithRangeByRangeNoisePerMetre) {
  SyntheticScene scene;
  SyntheticScanner::Params p = ExactScannerParams(361, 500);
  p.range_noise_sigma_m = 0.005;
  p.range_noise_per_m = 0.01;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 9);
  ASSERT_TRUE(s.ok());
  // Floor hits binned by true range: near (1-2 m) and far (4-6 m); sigma 5 mm + 1 cm/m.
  double sum2[2] = {0, 0}, sum_sigma2[2] = {0, 0};
  int n[2] = {0, 0};
  for (int row = 0; row < p.lines; ++row) {
    for (int col = 0; col < p.points_per_line; ++col) {
      const Eigen::Vector3d d = ExpectedRay(p, row, col);
      if (d.z() >= -1e-3) continue;
      const double t = 0.5 / -d.z();
      const int bin = t >= 1 && t < 2 ? 0 : t >= 4 && t < 6 ? 1 : -1;
      const int i = s->scan.Index(row, col);
      if (bin < 0 || !s->scan.IsValid(i)) continue;
      const double e = s->scan.points[i].cast<double>().norm() - t;
      sum2[bin] += e * e;
      const double sigma = 0.005 + 0.01 * t;
      sum_sigma2[bin] += sigma * sigma;
      ++n[bin];
    }
  }
  for (int b = 0; b < 2; ++b) {
    ASSERT_GT(n[b], 1000);
    EXPECT_NEAR(std::sqrt(sum2[b] / n[b]), std::sqrt(sum_sigma2[b] / n[b]), 0.05 * 0.05 * (b + 1))
        << "bin " << b;
  }
  EXPECT_GT(sum2[1] / n[1], 4 * sum2[0] / n[0]);  // far returns are much noisier
}

TEST(SyntheticScannerTest, MixedPixelsLieBetweenTheTwoSurfacesOfAnEdge) {
  // A box 2 m ahead (front face at x = 1.75) before a wall 6 m ahead: the box's left and
  // right edges are depth jumps of about 4 m.
  SyntheticScene scene;
  scene.walls = SceneWalls{Eigen::Vector2d(2.0, 0.0), Eigen::Vector2d(8.0, 8.0), Degrees(0), 3.0};
  OrientedBox box;
  box.center = Eigen::Vector3d(2.0, 0.0, 0.5);
  box.half_extents_m = Eigen::Vector3d(0.25, 0.5, 0.5);
  scene.objects.push_back({"box", {box}});
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  SyntheticScanner::Params p = ExactScannerParams(361, 250);
  auto between = [&](const SyntheticScan& scan) {
    int count = 0;
    for (int i = 0; i < scan.scan.size(); ++i) {
      if (!scan.scan.IsValid(i)) continue;
      const double x = scan.scan.points[i].x();
      // Not on the box (x 1.75-2.25) and not on the back wall (x 6): a mixed return.
      if (std::abs(scan.scan.points[i].z()) < 0.4 && x > 2.4 && x < 5.8 &&
          scan.kind[i] == SurfaceKind::kObject) {
        ++count;
      }
    }
    return count;
  };
  Result<SyntheticScan> clean = SyntheticScanner(p).Capture(scene, pose, 3);
  ASSERT_TRUE(clean.ok());
  EXPECT_EQ(between(*clean), 0);
  p.mixed_pixel_max_share = 0.5;
  Result<SyntheticScan> mixed = SyntheticScanner(p).Capture(scene, pose, 3);
  ASSERT_TRUE(mixed.ok());
  EXPECT_GT(between(*mixed), 10);
  // Away from edges nothing moves, and the labels are the centre ray's.
  EXPECT_EQ(mixed->kind, clean->kind);
  EXPECT_EQ(mixed->instance, clean->instance);
  int moved = 0;
  for (int i = 0; i < clean->scan.size(); ++i) {
    moved += clean->scan.IsValid(i) && clean->scan.points[i] != mixed->scan.points[i];
  }
  EXPECT_GT(moved, 10);
  EXPECT_LT(moved, clean->scan.CountValid() / 20);
  // The share never exceeds the maximum: a box point moves at most half way to the wall.
  for (int i = 0; i < clean->scan.size(); ++i) {
    if (!clean->scan.IsValid(i) || clean->kind[i] != SurfaceKind::kObject) continue;
    EXPECT_LE(mixed->scan.points[i].norm(), 0.5 * (clean->scan.points[i].norm() + 6.5) + 0.05);
  }
}

TEST(SyntheticScannerTest, RejectsDegenerateScenesAndPoses) {
  const SyntheticScanner scanner(ExactScannerParams());
  SyntheticScene scene;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  {
    SyntheticScene bad = scene;
    bad.objects.push_back({"x", {Sphere{{1, 0, 0}, 0.2}, Sphere{{2, 0, 0}, -0.1}}});
    Result<SyntheticScan> s = scanner.Capture(bad, pose, 1);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.status().message().find("scene.objects[0].parts[1]"), std::string::npos);
  }
  {
    SyntheticScene bad = scene;
    bad.floor.normal = Eigen::Vector3d(1, 0, 0);
    EXPECT_EQ(scanner.Capture(bad, pose, 1).status().code(), StatusCode::kInvalidArgument);
  }
  {
    SyntheticScene bad = scene;
    bad.objects.push_back(
        {"box", {OrientedBox{{1, 0, 0}, {0.1, 0.0, 0.1}, Eigen::Quaterniond::Identity()}}});
    EXPECT_EQ(scanner.Capture(bad, pose, 1).status().code(), StatusCode::kInvalidArgument);
  }
  Pose under = pose;
  under.position.z() = -0.1;
  Result<SyntheticScan> s = scanner.Capture(scene, under, 1);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("scanner_pose"), std::string::npos);
  SyntheticScanner::Params bad_params = ExactScannerParams();
  bad_params.lines = 1;
  EXPECT_EQ(SyntheticScanner(bad_params).Capture(scene, pose, 1).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(SyntheticScannerTest, RowsRiseInElevation) {
  SyntheticScene scene;
  scene.walls = SceneWalls{{3.0, 0.0}, {10.0, 10.0}, Degrees(0), 3.0};
  const SyntheticScanner::Params p = ExactScannerParams(181, 250);
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0.0, 0.0}, 0.5, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(scene, pose, 1);
  ASSERT_TRUE(s.ok());
  for (int col = 0; col < p.points_per_line; col += 20) {
    double last = -10;
    for (int row = 0; row < p.lines; ++row) {
      const int i = s->scan.Index(row, col);
      if (!s->scan.IsValid(i)) continue;
      const Eigen::Vector3f& q = s->scan.points[i];
      const double el = std::atan2(q.z(), std::hypot(q.x(), q.y()));
      EXPECT_GT(el, last);
      last = el;
    }
  }
}

}  // namespace
}  // namespace silhouette
