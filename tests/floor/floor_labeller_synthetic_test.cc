// Floor labelling (Stiene 2006 sec. 2) against the synthetic scanner's ground truth:
// flat, tilted and uneven floors with 1 cm range noise, people and boxes standing on
// them, walls and a ceiling. Prints the measured figures; asserts F1 >= 0.98 on floor,
// with the paper's Params and with our two refinements on (the labeller stays generic).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "silhouette/floor/floor_labeller.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

// The paper's Params with the refinements of FloorLabeller::Params on, at KittiHdl64()'s
// values (its 0.3 m step is the HDL-64E's, not this scanner's).
FloorLabeller::Params Refined() {
  FloorLabeller::Params p;
  p.max_foot_rise_m = 0.15;
  p.ground_planes.tile_rows = 4;
  p.ground_planes.tile_cols = 32;
  p.ground_planes.max_residual_m = 0.3;
  return p;
}

struct Scores {
  int tp = 0, fp = 0, fn = 0;
  // How often the label fits the truth: ceiling points labelled ceiling; wall points
  // and steep object surfaces (inclined over 30 deg, from the true normal; away from
  // edges, see Interior) labelled object. The rule itself calls level object surfaces
  // (box tops, undersides) floor or ceiling, so those are counted apart and only
  // reported.
  int ceiling = 0, ceiling_right = 0, wall = 0, wall_object = 0, steep = 0, steep_object = 0;
  int level_up = 0, level_up_floor = 0, level_down = 0, level_down_ceiling = 0;
  int person = 0, person_floor = 0;
  double Precision() const { return tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 1.0; }
  double Recall() const { return tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 1.0; }
  double F1() const {
    const double p = Precision(), r = Recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  void Add(const Scores& o) {
    tp += o.tp, fp += o.fp, fn += o.fn;
    ceiling += o.ceiling, ceiling_right += o.ceiling_right;
    wall += o.wall, wall_object += o.wall_object, steep += o.steep;
    steep_object += o.steep_object, level_up += o.level_up, level_up_floor += o.level_up_floor;
    level_down += o.level_down, level_down_ceiling += o.level_down_ceiling;
    person += o.person, person_floor += o.person_floor;
  }
};

// Whether the sweep below cell i, down to the first valid point at least 10 cm away,
// stays on the same surface: otherwise i sits at a jump or crease edge, where the slope
// to the lower neighbour spans two surfaces and says nothing about either.
bool Interior(const SyntheticScan& s, int i) {
  const Scan& scan = s.scan;
  const int col = i % scan.width;
  for (int row = i / scan.width - 1; row >= 0; --row) {
    const int j = scan.Index(row, col);
    if (!scan.IsValid(j)) continue;
    if (s.kind[j] != s.kind[i] || s.instance[j] != s.instance[i]) return false;
    if ((scan.points[j] - scan.points[i]).norm() >= 0.10f) return true;
  }
  return false;
}

Scores Score(const SyntheticScan& s, const LabelGrid& labels) {
  Scores sc;
  for (int i = 0; i < s.scan.size(); ++i) {
    if (!s.scan.IsValid(i)) {
      EXPECT_EQ(labels[i], PointLabel::kInvalid);
      continue;
    }
    const bool truth_floor = s.kind[i] == SurfaceKind::kFloor;
    const bool said_floor = labels[i] == PointLabel::kFloor;
    sc.tp += truth_floor && said_floor;
    sc.fp += !truth_floor && said_floor;
    sc.fn += truth_floor && !said_floor;
    switch (s.kind[i]) {
      case SurfaceKind::kCeiling:
        ++sc.ceiling;
        sc.ceiling_right += labels[i] == PointLabel::kCeiling;
        break;
      case SurfaceKind::kWall:
        ++sc.wall;
        sc.wall_object += labels[i] == PointLabel::kObject;
        break;
      case SurfaceKind::kObject: {
        const float nz = s.normal[i].z();
        if (std::abs(nz) < std::cos(30 * kPi / 180) && Interior(s, i)) {
          ++sc.steep;
          sc.steep_object += labels[i] == PointLabel::kObject;
        } else if (nz > std::cos(10 * kPi / 180)) {
          ++sc.level_up;
          sc.level_up_floor += said_floor;
        } else if (nz < -std::cos(10 * kPi / 180)) {
          ++sc.level_down;
          sc.level_down_ceiling += labels[i] == PointLabel::kCeiling;
        }
        if (s.instance_class[s.instance[i]] == "person") {
          ++sc.person;
          sc.person_floor += said_floor;
        }
        break;
      }
      default:
        break;
    }
  }
  return sc;
}

double Ratio(int a, int b) { return b > 0 ? static_cast<double>(a) / b : 1.0; }

void Print(const std::string& name, const Scores& s) {
  std::printf(
      "%-26s floor P %.4f R %.4f F1 %.4f | ceiling->ceiling %.4f (%d) | wall->object %.4f "
      "(%d) | steep interior object->object %.4f (%d) | level-up object->floor %.3f (%d) | "
      "level-down object->ceiling %.3f (%d) | person->floor %.4f (%d of %d)\n",
      name.c_str(), s.Precision(), s.Recall(), s.F1(), Ratio(s.ceiling_right, s.ceiling), s.ceiling,
      Ratio(s.wall_object, s.wall), s.wall, Ratio(s.steep_object, s.steep), s.steep,
      Ratio(s.level_up_floor, s.level_up), s.level_up, Ratio(s.level_down_ceiling, s.level_down),
      s.level_down, Ratio(s.person_floor, s.person), s.person_floor, s.person);
}

struct FloorCase {
  std::string name;
  double tilt_deg;
  double tilt_dir_deg;
  double wave_amplitude_m;
  double wavelength_m;
  bool room;
};

SyntheticScene MakeScene(const FloorCase& c) {
  SyntheticScene scene;
  const double t = c.tilt_deg * kPi / 180, a = c.tilt_dir_deg * kPi / 180;
  scene.floor.normal = {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)};
  if (c.wave_amplitude_m > 0) {
    const double k = 2 * kPi / c.wavelength_m;
    scene.floor.undulations.push_back({{k * 0.8, k * 0.6}, c.wave_amplitude_m, 0.4});
    scene.floor.undulations.push_back({{-k * 0.5, k * 1.3}, 0.5 * c.wave_amplitude_m, 2.0});
  }
  if (c.room) {
    scene.walls = SceneWalls{{3.5, 0.0}, {11.0, 10.0}, Degrees(5), 2.8};
    scene.ceiling = SceneCeiling{2.8, Eigen::Vector3d::UnitZ()};
  }
  AddPerson(scene, {3.0, 0.4}, Degrees(180), 1.75);
  AddPerson(scene, {5.0, -1.8}, Degrees(150), 1.65);
  AddBox(scene, {0.5, 0.5, 0.5}, {2.2, -1.2}, Degrees(20));
  AddBox(scene, {0.4, 0.6, 0.3}, {4.2, 2.0}, Degrees(-35));
  AddCylinder(scene, 0.2, 0.8, {6.0, 0.5});
  AddChair(scene, {3.5, 2.8}, Degrees(200));
  return scene;
}

class FloorOnSyntheticScansTest : public ::testing::TestWithParam<FloorCase> {};

TEST_P(FloorOnSyntheticScansTest, FloorF1AtLeast098) {
  const FloorCase& c = GetParam();
  const SyntheticScene scene = MakeScene(c);
  SyntheticScanner::Params sp;  // 361 x 500, 1 cm range noise
  sp.range_noise_sigma_m = 0.01;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0, 0}, 0.5, Degrees(0));
  Result<SyntheticScan> s = SyntheticScanner(sp).Capture(scene, pose, 17);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  Result<LabelGrid> refined_labels = FloorLabeller(Refined()).Label(s->scan);
  ASSERT_TRUE(refined_labels.ok());
  const Scores refined = Score(*s, *refined_labels);
  Print(c.name + " refined", refined);
  EXPECT_GE(refined.F1(), 0.98);
  EXPECT_LT(Ratio(refined.person_floor, refined.person), 0.05);
  Result<LabelGrid> labels = FloorLabeller(FloorLabeller::Params{}).Label(s->scan);
  ASSERT_TRUE(labels.ok());
  const Scores sc = Score(*s, *labels);
  Print(c.name, sc);
  EXPECT_GE(sc.F1(), 0.98);
  EXPECT_GT(sc.tp, 50000);
  EXPECT_GT(sc.steep, 3000);
  EXPECT_GE(Ratio(sc.steep_object, sc.steep), 0.95);
  EXPECT_GT(sc.person, 1000);
  EXPECT_LT(Ratio(sc.person_floor, sc.person), 0.05);
  if (c.room) {
    EXPECT_GT(sc.ceiling, 10000);
    EXPECT_GE(Ratio(sc.ceiling_right, sc.ceiling), 0.95);
    EXPECT_GT(sc.wall, 10000);
    EXPECT_GE(Ratio(sc.wall_object, sc.wall), 0.95);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Floors, FloorOnSyntheticScansTest,
    ::testing::Values(FloorCase{"flat_room", 0, 0, 0, 1, true},
                      FloorCase{"flat_open", 0, 0, 0, 1, false},
                      FloorCase{"tilted5_ahead_room", 5, 0, 0, 1, true},
                      FloorCase{"tilted10_ahead_room", 10, 0, 0, 1, true},
                      FloorCase{"tilted10_toward_open", 10, 180, 0, 1, false},
                      FloorCase{"tilted10_sideways_open", 10, 90, 0, 1, false},
                      FloorCase{"uneven2cm_2m_room", 0, 0, 0.02, 2.0, true},
                      FloorCase{"uneven1cm_1m_open", 0, 0, 0.01, 1.0, false},
                      FloorCase{"tilted5_uneven2cm_room", 5, 45, 0.02, 2.5, true}),
    [](const ::testing::TestParamInfo<FloorCase>& info) { return info.param.name; });

TEST(FloorOnDemoScenesTest, FloorF1AtLeast098OverTwentyDemoScans) {
  SyntheticScanner::Params sp;
  const SyntheticScanner scanner(sp);
  for (const bool refined : {false, true}) {
    const FloorLabeller labeller{refined ? Refined() : FloorLabeller::Params{}};
    Scores all;
    double worst_f1 = 1.0;
    for (int k = 0; k < 20; ++k) {
      const DemoScene demo = MakeDemoScene(k, 2006);
      Result<SyntheticScan> s = scanner.Capture(demo.scene, demo.scanner_pose, 100 + k);
      ASSERT_TRUE(s.ok());
      const Scores sc = Score(*s, *labeller.Label(s->scan));
      worst_f1 = std::min(worst_f1, sc.F1());
      all.Add(sc);
    }
    const std::string name = refined ? "demo scenes 0-19, refined" : "demo scenes 0-19 (sum)";
    Print(name, all);
    std::printf("%s: worst single-scan floor F1 %.4f\n", name.c_str(), worst_f1);
    EXPECT_GE(all.F1(), 0.98);
    EXPECT_GE(worst_f1, 0.98);
    EXPECT_GE(Ratio(all.ceiling_right, all.ceiling), 0.95);
    EXPECT_GE(Ratio(all.wall_object, all.wall), 0.95);
    EXPECT_GE(Ratio(all.steep_object, all.steep), 0.95);
  }
}

}  // namespace
}  // namespace silhouette
