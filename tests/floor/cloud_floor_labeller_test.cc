#include "silhouette/floor/cloud_floor_labeller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// A spinning lidar 1.7 m above flat ground, pitched by `pitch_deg` (world_from_scanner
// = `pose`), its list written ring by ring (as KITTI's .bin): 32 rings from -25 to -2
// deg in its own frame, 900 points per turn; a wall 0.8 m high across x = 6 m for
// |azimuth| < 20 deg. Points in the scanner frame; truth_floor marks the ground points.
// Every 50th ray has a second return 2 cm behind the first when `doubles`.
struct RingScene {
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> truth_floor;
  Pose pose;
};

RingScene MakeRingScene(double pitch_deg = 0, bool doubles = false) {
  RingScene s;
  s.pose.orientation = Eigen::AngleAxisd(pitch_deg * kPi / 180, Eigen::Vector3d::UnitY());
  constexpr int kRings = 32, kPerRing = 900;
  for (int ring = kRings - 1; ring >= 0; --ring) {  // top ring first, as the HDL-64E
    const double el = (-25.0 + 23.0 * ring / (kRings - 1)) * kPi / 180;
    for (int j = 0; j < kPerRing; ++j) {
      const double az = -kPi + (j + 0.5) * 2 * kPi / kPerRing;
      const Eigen::Vector3d beam(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                 std::sin(el));
      const Eigen::Vector3d dir = s.pose.orientation * beam;  // in the world
      if (dir.z() > -0.02) continue;                          // sky or beyond 85 m
      double t = -1.7 / dir.z();                              // to the ground
      bool floor = true;
      if (std::abs(std::atan2(dir.y(), dir.x())) < 20 * kPi / 180 && dir.x() * t > 6.0) {
        const double tw = 6.0 / dir.x();  // to the wall
        if (1.7 + dir.z() * tw <= 0.8) {
          t = tw;
          floor = false;
        }
      }
      s.points.push_back((beam * t).cast<float>());
      s.truth_floor.push_back(floor);
      if (doubles && j % 50 == 0) {
        s.points.push_back((beam * (t + 0.02)).cast<float>());
        s.truth_floor.push_back(floor);
      }
    }
  }
  return s;
}

TEST(CloudFloorLabellerTest, ParamsValidateNamingTheField) {
  CloudFloorLabeller::Params p;
  EXPECT_TRUE(p.Validate().ok());
  EXPECT_TRUE(CloudFloorLabeller::Params::KittiHdl64().Validate().ok());
  p.spare_columns = -1;
  EXPECT_NE(p.Validate().message().find("spare_columns"), std::string::npos);
  p = {};
  p.labeller.min_step_m = -1;
  EXPECT_NE(p.Validate().message().find("min_step_m"), std::string::npos);
  p = {};
  p.organizer.columns = -1;
  EXPECT_NE(p.Validate().message().find("columns"), std::string::npos);
  EXPECT_EQ(CloudFloorLabeller(p).Label({Eigen::Vector3f(1, 0, 0)}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(CloudFloorLabeller({}).Label({}).status().code(), StatusCode::kInvalidArgument);
}

TEST(CloudFloorLabellerTest, EveryPointGetsItsCellsOrItsNearestRowNeighboursLabel) {
  // The second returns lose their cells to the first.
  RingScene scene = MakeRingScene(0, true);
  // Unusable entries keep their place and get kInvalid.
  for (size_t i = 5; i < scene.points.size(); i += 97) scene.points[i] = Eigen::Vector3f::Zero();
  for (size_t i = 11; i < scene.points.size(); i += 89) scene.points[i].setConstant(kNaN);
  const CloudFloorLabeller::Params params;
  Result<std::vector<PointLabel>> labels = CloudFloorLabeller(params).Label(scene.points);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  ASSERT_EQ(labels->size(), scene.points.size());

  // The grid and its labels, made here from the stages themselves.
  std::vector<int> cell_of;
  Result<Scan> scan = ScanOrganizer(params.organizer).Organize(scene.points, &cell_of);
  ASSERT_TRUE(scan.ok());
  EXPECT_EQ(scan->height, 32);
  const LabelGrid grid = *FloorLabeller(params.labeller).Label(*scan);
  int kept = 0, lost = 0, floor_right = 0, floor_truth = 0, wall_object = 0, wall = 0;
  for (size_t i = 0; i < scene.points.size(); ++i) {
    const Eigen::Vector3f& p = scene.points[i];
    if (!p.allFinite() || p.squaredNorm() == 0) {
      EXPECT_EQ((*labels)[i], PointLabel::kInvalid) << i;
      continue;
    }
    const int cell = cell_of[i];
    ASSERT_GE(cell, 0) << i;
    if (scan->points[cell] == p) {
      ++kept;
      EXPECT_EQ((*labels)[i], grid[cell]) << i;
    } else {
      // The nearest valid point of its row within spare_columns columns.
      ++lost;
      const int row = cell / scan->width, col = cell % scan->width;
      int best = -1;
      for (int c = std::max(0, col - params.spare_columns);
           c <= std::min(scan->width - 1, col + params.spare_columns); ++c) {
        const int j = scan->Index(row, c);
        if (!scan->IsValid(j)) continue;
        if (best < 0 || (scan->points[j] - p).norm() < (scan->points[best] - p).norm()) best = j;
      }
      ASSERT_GE(best, 0);
      EXPECT_EQ((*labels)[i], grid[best]) << i;
    }
    if (scene.truth_floor[i]) {
      ++floor_truth;
      floor_right += (*labels)[i] == PointLabel::kFloor;
    } else {
      ++wall;
      wall_object += (*labels)[i] == PointLabel::kObject;
    }
  }
  EXPECT_GT(lost, 400);
  EXPECT_GT(kept, 25000);
  EXPECT_GT(static_cast<double>(floor_right) / floor_truth, 0.98);
  EXPECT_GT(wall, 300);
  EXPECT_GT(static_cast<double>(wall_object) / wall, 0.9);
}

TEST(CloudFloorLabellerTest, PoseLevelsTheScan) {
  // The lidar pitched down by 25 deg: its ground slopes by up to 25 deg in its frame.
  const RingScene scene = MakeRingScene(25);
  const CloudFloorLabeller labeller{CloudFloorLabeller::Params{}};
  auto recall = [&](const std::vector<PointLabel>& labels) {
    int floor = 0, right = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      floor += scene.truth_floor[i];
      right += scene.truth_floor[i] && labels[i] == PointLabel::kFloor;
    }
    return static_cast<double>(right) / floor;
  };
  const double levelled = recall(*labeller.Label(scene.points, scene.pose));
  const double raw = recall(*labeller.Label(scene.points));
  std::printf("lidar pitched 25 deg: floor recall levelled %.4f, unlevelled %.4f\n", levelled, raw);
  EXPECT_GT(levelled, 0.98);
  EXPECT_LT(raw, levelled - 0.05);
}

}  // namespace
}  // namespace silhouette
