#include "silhouette/floor/support_plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "silhouette/floor/floor_labeller.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A demo room scanned with the scanner tilted by `pitch` and `roll`, the pose then
// dropped (as a depth camera or hand-held scanner gives none). `up` receives the floor's
// normal in the scanner frame (the demo floors tilt a little), which the finder must
// recover.
Scan TiltedScanWithoutPose(double pitch_deg, double roll_deg, Eigen::Vector3d* up,
                           SyntheticScan* truth = nullptr, int demo = 2) {
  const DemoScene d = MakeDemoScene(demo, 7);
  SyntheticScanner::Params sp;
  sp.range_noise_sigma_m = 0.01;
  const Pose pose = ScannerPoseOnFloor(d.scene.floor, {0, 0}, 0.6, Degrees(0), Degrees(pitch_deg),
                                       Degrees(roll_deg));
  Result<SyntheticScan> s = SyntheticScanner(sp).Capture(d.scene, pose, 11);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  *up = pose.orientation.inverse() * d.scene.floor.normal.normalized();  // the floor's
  Scan scan = s->scan;
  scan.pose = Pose{};
  if (truth) *truth = std::move(s).value();
  return scan;
}

TEST(SupportPlaneFinderTest, RecoversTheFloorOfATiltedScanWithoutPose) {
  const SupportPlaneFinder finder({});
  for (const auto& [pitch, roll] : {std::pair{0.0, 0.0}, {5.0, -3.0}, {-20.0, 10.0}, {45.0, 0.0}}) {
    Eigen::Vector3d up;
    const Scan scan = TiltedScanWithoutPose(pitch, roll, &up);
    ASSERT_TRUE(HasNoPose(scan));
    Result<SupportPlane> plane = finder.Find(scan);
    ASSERT_TRUE(plane.ok()) << plane.status().ToString();
    const double error_deg = std::acos(std::min(1.0, plane->normal.dot(up))) / kDeg;
    std::printf("pitch %.0f roll %.0f: normal off by %.3f deg, %d inliers, %.2f m below\n", pitch,
                roll, error_deg, plane->inliers, plane->offset);
    EXPECT_LT(error_deg, 0.5) << "pitch " << pitch << " roll " << roll;
    EXPECT_NEAR(plane->offset, 0.6, 0.05);  // the scanner's height above the floor
    EXPECT_NEAR(plane->tilt_rad, std::acos(up.z()), 0.5 * kDeg);  // searched around z
    // Levelling by it makes the floor horizontal.
    EXPECT_LT((plane->LevelledFromScanner() * up - Eigen::Vector3d::UnitZ()).norm(), 0.01);
  }
}

TEST(SupportPlaneFinderTest, LevellingByItRestoresTheFloorLabelsOfAPitchedScan) {
  // Pitched 30 deg down without a pose, the floor slopes by 30 deg to the slope rule.
  Eigen::Vector3d up;
  SyntheticScan truth;
  const Scan scan = TiltedScanWithoutPose(30.0, 0.0, &up, &truth);
  Result<SupportPlane> plane = SupportPlaneFinder({}).Find(scan);
  ASSERT_TRUE(plane.ok()) << plane.status().ToString();
  const FloorLabeller labeller{FloorLabeller::Params{}};
  const auto recall = [&](const LabelGrid& labels) {
    int hit = 0, floor = 0;
    for (int i = 0; i < scan.size(); ++i) {
      if (truth.kind[i] != SurfaceKind::kFloor) continue;
      ++floor;
      hit += labels[i] == PointLabel::kFloor;
    }
    return static_cast<double>(hit) / floor;
  };
  const double raw = recall(*labeller.Label(scan));
  const double levelled = recall(*labeller.Label(scan, plane->LevelledFromScanner()));
  const double posed = recall(*labeller.Label(truth.scan));  // levelled by the true pose
  std::printf(
      "pitched 30 deg, no pose: floor recall %.4f raw, %.4f levelled by the plane, %.4f by the "
      "true pose\n",
      raw, levelled, posed);
  EXPECT_GT(levelled, posed - 0.01);
  EXPECT_LT(raw, levelled - 0.2);
}

TEST(SupportPlaneFinderTest, TakesTheFloorNotAWallSeenAtTheSameTilt) {
  // A camera pitched 45 deg down, 1.2 m above the floor, 2 m before a wall, 1 m below a
  // ceiling: in its frame the floor's and the wall's normals are both 45 deg off its z
  // axis; the floor is lower in the view. The ceiling faces the camera from above and is
  // never a candidate.
  const Eigen::Vector3d up(-std::sin(45 * kDeg), 0, std::cos(45 * kDeg));    // world up
  const Eigen::Vector3d ahead(std::cos(45 * kDeg), 0, std::sin(45 * kDeg));  // horizontal
  Scan scan;
  scan.width = 120;
  scan.height = 120;
  int floor = 0, wall = 0, ceiling = 0;
  for (int r = 0; r < scan.height; ++r) {
    for (int c = 0; c < scan.width; ++c) {
      const double az = (c - 60) * 0.5 * kDeg, el = (r - 60) * 1.4 * kDeg;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      double t = std::numeric_limits<double>::infinity();
      int hit = -1;
      const auto plane = [&](const Eigen::Vector3d& n, double offset, int id) {
        const double along = n.dot(dir);
        if (along <= 1e-6) return;
        const double at = offset / along;
        if (at < t) t = at, hit = id;
      };
      plane(-up, 1.2, 0);    // floor: up . p = -1.2
      plane(ahead, 2.0, 1);  // wall: ahead . p = 2
      plane(up, 1.0, 2);     // ceiling: up . p = 1
      floor += hit == 0;
      wall += hit == 1;
      ceiling += hit == 2;
      scan.points.push_back((t * dir).cast<float>());
      scan.valid.push_back(1);
    }
  }
  std::printf("floor %d points, wall %d points, ceiling %d points\n", floor, wall, ceiling);
  ASSERT_GT(ceiling, scan.size() / 50);
  ASSERT_GT(wall, scan.size() / 5);
  ASSERT_GT(floor, scan.size() / 5);
  Result<SupportPlane> plane = SupportPlaneFinder({}).Find(scan);
  ASSERT_TRUE(plane.ok()) << plane.status().ToString();
  EXPECT_GT(plane->normal.dot(up), std::cos(0.1 * kDeg));
  EXPECT_NEAR(plane->offset, 1.2, 1e-3);
}

TEST(SupportPlaneFinderTest, NotFoundWithoutAPlaneBelowTheScanner) {
  // A wall straight ahead: its normal is 90 deg off the scanner's up axis.
  Scan scan;
  scan.width = 50;
  scan.height = 40;
  for (int r = 0; r < scan.height; ++r) {
    for (int c = 0; c < scan.width; ++c) {
      scan.points.emplace_back(3.0f, 0.05f * (c - 25), 0.05f * (r - 20));
      scan.valid.push_back(1);
    }
  }
  Result<SupportPlane> plane = SupportPlaneFinder({}).Find(scan);
  ASSERT_FALSE(plane.ok());
  EXPECT_EQ(plane.status().code(), StatusCode::kNotFound) << plane.status().ToString();
}

TEST(SupportPlaneFinderTest, RejectsBadParamsAndScansNamingTheField) {
  using P = SupportPlaneFinder::Params;
  const auto message = [](void (*edit)(P&)) {
    P p;
    edit(p);
    return p.Validate().message();
  };
  EXPECT_TRUE(P{}.Validate().ok());
  EXPECT_NE(message([](P& p) { p.sample_points = 2; }).find("sample_points"), std::string::npos);
  EXPECT_NE(message([](P& p) { p.iterations = 0; }).find("iterations"), std::string::npos);
  EXPECT_NE(message([](P& p) { p.inlier_distance_m = 0; }).find("inlier_distance_m"),
            std::string::npos);
  EXPECT_NE(message([](P& p) { p.max_tilt = Degrees(90); }).find("max_tilt"), std::string::npos);
  EXPECT_NE(message([](P& p) { p.min_sensor_height_m = -1; }).find("min_sensor_height_m"),
            std::string::npos);
  EXPECT_NE(message([](P& p) { p.min_support_fraction = 0; }).find("min_support_fraction"),
            std::string::npos);
  EXPECT_NE(message([](P& p) { p.max_planes = 0; }).find("max_planes"), std::string::npos);
  EXPECT_NE(message([](P& p) { p.low_preference = 1.5; }).find("low_preference"),
            std::string::npos);
  EXPECT_NE(message([](P& p) { p.refits = -1; }).find("refits"), std::string::npos);

  Scan bad;
  bad.width = 2;
  bad.height = 1;
  bad.points = {Eigen::Vector3f(1, 0, -1), Eigen::Vector3f(NAN, 0, 0)};
  bad.valid = {1, 1};
  Result<SupportPlane> plane = SupportPlaneFinder({}).Find(bad);
  ASSERT_FALSE(plane.ok());
  EXPECT_EQ(plane.status().code(), StatusCode::kInvalidArgument);
}

TEST(SupportPlaneFinderTest, HasNoPoseOnlyForTheIdentity) {
  Scan scan;
  EXPECT_TRUE(HasNoPose(scan));
  scan.pose.position.z() = 0.5;
  EXPECT_FALSE(HasNoPose(scan));
  scan.pose = Pose{};
  scan.pose.orientation = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY());
  EXPECT_FALSE(HasNoPose(scan));
}

}  // namespace
}  // namespace silhouette
