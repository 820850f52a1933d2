#include "silhouette/floor/wall_labeller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureScan;
using testing::FixtureScene;
using testing::MakeFixtureScan;

const Eigen::Vector3f kUp = Eigen::Vector3f::UnitZ();

// The wall 6 m ahead (x = 6, 6.9 m wide and 3.2 m tall in the default grid) and the
// floor 1 m below the scanner, both kObject / kFloor as the floor labeller leaves them:
// WallFloorBoxScene without its box.
FixtureScene WallAndFloor() {
  FixtureScene s = testing::WallFloorBoxScene();
  s.boxes.clear();
  return s;
}

struct Counts {
  int wall_points = 0;  // points on the wall plane (surface 0)
  int wall_labelled = 0;
  int others_labelled = 0;  // points elsewhere labelled wall
  int floor_kept = 0;
};

Counts CountLabels(const FixtureScan& f, const LabelGrid& labels) {
  Counts c;
  for (int i = 0; i < f.scan.size(); ++i) {
    const bool wall = labels[i] == PointLabel::kWall;
    if (f.surface[i] == 0) {
      ++c.wall_points;
      c.wall_labelled += wall;
    } else {
      c.others_labelled += wall;
    }
    c.floor_kept += f.labels[i] == PointLabel::kFloor && labels[i] == PointLabel::kFloor;
  }
  return c;
}

LabelGrid LabelOk(const WallLabeller& labeller, const FixtureScan& f,
                  const Eigen::Vector3f& up = kUp) {
  LabelGrid labels = f.labels;
  Result<int> n = labeller.Label(f.scan, up, labels);
  EXPECT_TRUE(n.ok()) << n.status().ToString();
  return labels;
}

int Count(const LabelGrid& labels, PointLabel l) {
  return static_cast<int>(std::count(labels.begin(), labels.end(), l));
}

TEST(WallLabellerTest, TheWallBecomesWallAndTheBoxBeforeItAndTheFloorStay) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());  // box 3-3.4 m ahead
  const WallLabeller labeller({});
  LabelGrid labels = f.labels;
  Result<int> n = labeller.Label(f.scan, kUp, labels);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  const Counts c = CountLabels(f, labels);
  EXPECT_EQ(*n, c.wall_labelled + c.others_labelled);
  EXPECT_GT(c.wall_labelled, 0.97 * c.wall_points) << c.wall_labelled << " of " << c.wall_points;
  EXPECT_EQ(c.others_labelled, 0);
  EXPECT_EQ(c.floor_kept, Count(f.labels, PointLabel::kFloor));
}

TEST(WallLabellerTest, APlaneSmallerThanAWallStaysObjectWhateverItsShape) {
  // A cupboard-sized face 1.2 m wide and 1.2 m tall, 4 m ahead, with no wall behind it.
  FixtureScene scene;
  scene.planes.push_back({-Eigen::Vector3d::UnitZ(), 1.0, PointLabel::kFloor});
  scene.boxes.push_back({Eigen::Vector3d(4.0, -0.6, -1.0), Eigen::Vector3d(4.5, 0.6, 0.2)});
  const FixtureScan f = MakeFixtureScan(scene);
  EXPECT_EQ(Count(LabelOk(WallLabeller({}), f), PointLabel::kWall), 0);
  // The extent decides: under a 1 m bound each way the same face is a wall.
  WallLabeller::Params small;
  small.min_width_m = 1.0;
  small.min_height_m = 1.0;
  EXPECT_GT(Count(LabelOk(WallLabeller(small), f), PointLabel::kWall), 0);
}

TEST(WallLabellerTest, ABoxStandingAgainstTheWallStaysObject) {
  // 20 cm deep, its back on the wall: the renderer's jump rule joins its front to the
  // wall beside it, so without the wall labels the two would be one surface.
  FixtureScene scene = WallAndFloor();
  scene.boxes.push_back({Eigen::Vector3d(5.8, -0.3, -1.0), Eigen::Vector3d(6.0, 0.3, 0.8)});
  const FixtureScan f = MakeFixtureScan(scene);
  const LabelGrid labels = LabelOk(WallLabeller({}), f);
  int box = 0, box_object = 0, front = 0, front_object = 0;
  for (int i = 0; i < f.scan.size(); ++i) {
    if (f.surface[i] != 2) continue;
    ++box;
    box_object += labels[i] == PointLabel::kObject;
    if (f.scan.points[i].x() < 5.81f) {
      ++front;
      front_object += labels[i] == PointLabel::kObject;
    }
  }
  ASSERT_GT(front, 50);
  EXPECT_EQ(front_object, front);
  EXPECT_GT(box_object, 0.9 * box) << box_object << " of " << box;
  const Counts c = CountLabels(f, labels);
  EXPECT_GT(c.wall_labelled, 0.97 * c.wall_points);
}

TEST(WallLabellerTest, RangeNoiseAndATiltedScannerStillFindTheWall) {
  FixtureScan f = MakeFixtureScan(WallAndFloor());
  // 1 cm + 2.5 mm per metre along each ray (the 3DLS of the wild protocol).
  std::mt19937 rng(5);
  std::normal_distribution<float> unit(0.0f, 1.0f);
  for (int i = 0; i < f.scan.size(); ++i) {
    if (!f.scan.valid[i]) continue;
    Eigen::Vector3f& p = f.scan.points[i];
    const float r = p.norm();
    p *= (r + (0.01f + 0.0025f * r) * unit(rng)) / r;
  }
  const WallLabeller labeller({});
  const Counts level = CountLabels(f, LabelOk(labeller, f));
  EXPECT_GT(level.wall_labelled, 0.95 * level.wall_points);
  // The same scan from a scanner pitched 5 deg and rolled 3 deg, with `up` given.
  const Eigen::Matrix3f tilt =
      (Eigen::AngleAxisf(5.0f * std::numbers::pi_v<float> / 180, Eigen::Vector3f::UnitY()) *
       Eigen::AngleAxisf(3.0f * std::numbers::pi_v<float> / 180, Eigen::Vector3f::UnitX()))
          .toRotationMatrix();
  FixtureScan tilted = f;
  for (Eigen::Vector3f& p : tilted.scan.points) p = tilt * p;
  const Counts t = CountLabels(tilted, LabelOk(labeller, tilted, tilt * kUp));
  EXPECT_GT(t.wall_labelled, 0.95 * t.wall_points);
  EXPECT_EQ(t.others_labelled, 0);
}

TEST(WallLabellerTest, OffLabelsNothing) {
  const FixtureScan f = MakeFixtureScan(WallAndFloor());
  WallLabeller::Params off;
  off.enabled = false;
  LabelGrid labels = f.labels;
  Result<int> n = WallLabeller(off).Label(f.scan, kUp, labels);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0);
  EXPECT_EQ(labels, f.labels);
}

TEST(WallLabellerTest, BadInputIsInvalidArgumentNamingIt) {
  const FixtureScan f = MakeFixtureScan(WallAndFloor());
  const WallLabeller labeller({});
  LabelGrid short_labels(5, PointLabel::kObject);
  Result<int> n = labeller.Label(f.scan, kUp, short_labels);
  ASSERT_EQ(n.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(n.status().message().find("labels"), std::string::npos);
  LabelGrid labels = f.labels;
  n = labeller.Label(f.scan, Eigen::Vector3f::Zero(), labels);
  ASSERT_EQ(n.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(n.status().message().find("up"), std::string::npos);
  EXPECT_EQ(labels, f.labels);
}

TEST(WallLabellerParamsTest, DefaultsValidateAndValidateNamesTheField) {
  EXPECT_TRUE(WallLabeller::Params{}.Validate().ok());
  const auto message = [](auto mutate) {
    WallLabeller::Params p;
    mutate(p);
    const Status st = p.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    return st.message();
  };
  EXPECT_NE(message([](auto& p) { p.tile_rows = 1; }).find("tile_rows"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.min_tile_points = 65; }).find("min_tile_points"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.max_rms_m = 0; }).find("max_rms_m"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.max_tilt = Degrees(90); }).find("max_tilt"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.min_width_m = -1; }).find("min_width_m"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.band_m = NAN; }).find("band_m"), std::string::npos);
  WallLabeller::Params bad;
  bad.min_height_m = 0;
  const FixtureScan f = MakeFixtureScan(WallAndFloor());
  LabelGrid labels = f.labels;
  EXPECT_EQ(WallLabeller(bad).Label(f.scan, kUp, labels).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
