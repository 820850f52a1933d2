#include "silhouette/floor/floor_labeller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "silhouette/synth/demo_scenes.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

// ../shared/REFERENCE.md A.1 and the header transcribed as plainly as possible, in double with
// atan2, with the foot-of-objects refinement when Params ask for it (the ground planes
// are tested apart): the labeller's vectorised search must give the same labels. Points
// whose label hangs on rounding (a candidate within 1e-5 relative of min_step, two
// equally far fallback neighbours, alpha within 1e-4 rad of a sector boundary, a rise
// within 1e-5 m of max_foot_rise_m) are marked `ambiguous` and not compared.
struct Reference {
  LabelGrid labels;
  std::vector<uint8_t> ambiguous;
};

Reference ReferenceLabels(const Scan& scan, const FloorLabeller::Params& p) {
  const Eigen::Matrix3d level = p.level_with_pose
                                    ? scan.pose.orientation.normalized().toRotationMatrix()
                                    : Eigen::Matrix3d::Identity();
  auto cylindrical = [&](int i) {
    const Eigen::Vector3d q = level * scan.points[i].cast<double>();
    return Eigen::Vector2d(std::hypot(q.x(), q.y()), q.z());
  };
  const double tau = p.tau.radians();
  Reference out{LabelGrid(scan.size(), PointLabel::kInvalid), std::vector<uint8_t>(scan.size(), 0)};
  for (int col = 0; col < scan.width; ++col) {
    for (int row = 0; row < scan.height; ++row) {
      const int i = scan.Index(row, col);
      if (!scan.IsValid(i)) continue;
      const Eigen::Vector3d pi = scan.points[i].cast<double>();
      bool ambiguous = false;
      // Nearest valid point >= min_step within max_step_rows in `dir`, else the farthest
      // seen; `cut` when the sweep ended first.
      struct Found {
        int index = -1;
        bool far_enough = false, cut = false;
      };
      auto search = [&](int dir) {
        Found f;
        double best_d = -1, second_d = -1;
        for (int k = 1; k <= p.max_step_rows; ++k) {
          const int q = row + dir * k;
          if (q < 0 || q >= scan.height) {
            f.cut = true;
            break;
          }
          const int j = scan.Index(q, col);
          if (!scan.IsValid(j)) continue;
          const double d = (pi - scan.points[j].cast<double>()).norm();
          if (std::abs(d - p.min_step_m) <= 1e-5 * p.min_step_m + 1e-7) ambiguous = true;
          if (d >= p.min_step_m) {
            f.index = j;
            f.far_enough = true;
            return f;
          }
          if (d > best_d) {
            second_d = best_d;
            best_d = d;
            f.index = j;
          } else if (d > second_d) {
            second_d = d;
          }
        }
        if (second_d >= 0 && best_d - second_d <= 1e-6 * best_d) ambiguous = true;
        return f;
      };
      // The header's rule: the nearest far-enough point below; where the sweep begins
      // first, or nothing valid lies below within reach, the nearest far-enough point
      // above; else the farthest seen below, else above.
      const Found down = search(-1);
      int neighbour = down.index, direction = -1;
      if (!down.far_enough && (down.cut || down.index < 0)) {
        const Found up = search(+1);
        if (up.far_enough || down.index < 0) {
          neighbour = up.index;
          direction = +1;
        }
      }
      if (neighbour < 0) {
        out.labels[i] = PointLabel::kObject;
        continue;
      }
      // The sector of the slope from the lower of two points to the upper.
      auto sector = [&](int lower_index, int upper_index) {
        const Eigen::Vector2d lower = cylindrical(lower_index), upper = cylindrical(upper_index);
        const double dr = upper.x() - lower.x(), dz = upper.y() - lower.y();
        double alpha = std::atan2(dz, dr);
        if (alpha < -kPi / 2) alpha += 2 * kPi;  // into [-pi/2, 3pi/2)
        if (std::abs(alpha - tau) < 1e-4 || std::abs(alpha - (kPi - tau)) < 1e-4) {
          ambiguous = true;
        }
        if (dr == 0 && dz == 0) ambiguous = true;  // no slope at all
        return alpha < tau          ? PointLabel::kFloor
               : alpha <= kPi - tau ? PointLabel::kObject
                                    : PointLabel::kCeiling;
      };
      PointLabel label = direction < 0 ? sector(neighbour, i) : sector(i, neighbour);
      // Foot of objects: floor from the nearest far-enough neighbour below, rising more
      // than max_foot_rise_m above it, and not floor up to the neighbour above.
      if (std::isfinite(p.max_foot_rise_m) && label == PointLabel::kFloor && direction < 0 &&
          down.far_enough) {
        const double rise = cylindrical(i).y() - cylindrical(neighbour).y();
        if (std::abs(rise - p.max_foot_rise_m) < 1e-5) ambiguous = true;
        if (rise > p.max_foot_rise_m) {
          const Found up = search(+1);
          if (up.index >= 0 && sector(i, up.index) != PointLabel::kFloor) {
            label = PointLabel::kObject;
          }
        }
      }
      out.labels[i] = label;
      out.ambiguous[i] = ambiguous;
    }
  }
  return out;
}

// Labels must equal the reference except at ambiguous points, which must be rare.
// The reference transcribes the slope rule and the foot refinement; the low-ceiling and
// noise rules, which only turn floor and ceiling into object afterwards, are tested apart.
void ExpectMatchesReference(const Scan& scan, const FloorLabeller::Params& params,
                            const std::string& what) {
  FloorLabeller::Params p = params;
  p.min_ceiling_height_m = 0;
  p.noise_window = 0;
  Result<LabelGrid> labels = FloorLabeller(p).Label(scan);
  ASSERT_TRUE(labels.ok()) << what << ": " << labels.status().ToString();
  const Reference ref = ReferenceLabels(scan, p);
  int mismatches = 0, ambiguous = 0, first = -1;
  for (int i = 0; i < scan.size(); ++i) {
    if (ref.ambiguous[i]) {
      ++ambiguous;
      continue;
    }
    if ((*labels)[i] != ref.labels[i]) {
      if (first < 0) first = i;
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0) << what << ": first at cell " << first << " (row "
                           << (first >= 0 ? first / scan.width : -1) << ")";
  EXPECT_LT(ambiguous, scan.size() / 1000 + 1) << what;
}

// A scan with one column of two points: the upper one `step_m` from the lower one at
// slope `alpha` in the x-z plane (r = x there).
Scan TwoPointColumn(double alpha, double step_m = 0.1) {
  Scan s;
  s.width = 1;
  s.height = 2;
  s.points = {Eigen::Vector3f(2.0f, 0.0f, -0.5f),
              Eigen::Vector3f(static_cast<float>(2.0 + step_m * std::cos(alpha)), 0.0f,
                              static_cast<float>(-0.5 + step_m * std::sin(alpha)))};
  s.valid = {1, 1};
  return s;
}

// The paper's rule alone: the default Params without the low-ceiling and noise rules.
FloorLabeller::Params PaperRule() {
  FloorLabeller::Params p;
  p.min_ceiling_height_m = 0;
  p.noise_window = 0;
  return p;
}

// A grid of `cols` sweeps: `floor_rows` rows of floor (z = -0.5 m, 0.3 m farther per
// row), then a wall 6 m away rising 6 cm per row, with the wall cells `pushed` (row,
// col) 0.5 m farther: range noise that turns their slopes flat.
Scan FloorAndWall(int cols, int floor_rows, int wall_rows,
                  const std::vector<std::pair<int, int>>& pushed) {
  Scan s;
  s.width = cols;
  s.height = floor_rows + wall_rows;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < cols; ++col) {
      const float y = 0.1f * (col - cols / 2);
      s.points.push_back(row < floor_rows
                             ? Eigen::Vector3f(2.0f + 0.3f * row, y, -0.5f)
                             : Eigen::Vector3f(6.0f, y, -0.5f + 0.06f * (row - floor_rows + 1)));
      s.valid.push_back(1);
    }
  }
  for (const auto& [row, col] : pushed) s.points[static_cast<size_t>(row) * cols + col].x() += 0.5f;
  return s;
}

Scan DemoScan(int index, uint64_t seed, double dropout = 0.0, int cols = 361, int rows = 500) {
  const DemoScene demo = MakeDemoScene(index, seed);
  SyntheticScanner::Params p;
  p.points_per_line = cols;
  p.lines = rows;
  p.dropout_probability = dropout;
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(demo.scene, demo.scanner_pose, seed + 1);
  EXPECT_TRUE(s.ok());
  return std::move(s->scan);
}

// A point of a wall that range noise pushed back reads as floor, the one above it as
// ceiling: with noise_window they become object, since the wall's points around them
// are; with 0 they stay the paper's. The floor below the wall, floor on its side below,
// stays floor.
TEST(FloorLabellerTest, FloorAndCeilingAmidObjectPointsOfTheSweepBecomeObject) {
  constexpr int kCols = 20;
  const Scan scan = FloorAndWall(kCols, 10, 30, {{20, 5}, {30, 15}, {31, 15}});
  const auto labels = [&](int noise_window) {
    FloorLabeller::Params p;
    p.min_ceiling_height_m = 0;  // the wall is 1.8 m high: its ceiling labels are all low
    p.noise_window = noise_window;
    Result<LabelGrid> l = FloorLabeller(p).Label(scan);
    EXPECT_TRUE(l.ok()) << l.status().ToString();
    return l.ok() ? *l : LabelGrid{};
  };
  const auto count = [](const LabelGrid& l, PointLabel label) {
    return std::count(l.begin(), l.end(), label);
  };
  const auto at = [](const LabelGrid& l, int row, int col) { return l[row * kCols + col]; };
  ASSERT_EQ(FloorLabeller::Params{}.noise_window, 8);
  const LabelGrid paper = labels(0);
  const int floor_cells = kCols * 11;  // the floor rows and the wall's foot, sloping down to them
  ASSERT_EQ(at(paper, 20, 5), PointLabel::kFloor);
  ASSERT_EQ(at(paper, 21, 5), PointLabel::kCeiling);
  ASSERT_EQ(at(paper, 30, 15), PointLabel::kFloor);
  ASSERT_EQ(at(paper, 31, 15), PointLabel::kObject);
  ASSERT_EQ(at(paper, 32, 15), PointLabel::kCeiling);
  ASSERT_EQ(count(paper, PointLabel::kFloor), floor_cells + 2);
  const LabelGrid cleaned = labels(8);
  EXPECT_EQ(count(cleaned, PointLabel::kFloor), floor_cells);
  EXPECT_EQ(count(cleaned, PointLabel::kCeiling), 0);
  EXPECT_EQ(count(cleaned, PointLabel::kObject), scan.size() - floor_cells);
  // With a window of one point each way, a lone label between two object points goes;
  // the floor and ceiling pair does not (each has the other as its neighbour).
  const LabelGrid ones = labels(1);
  EXPECT_EQ(at(ones, 20, 5), PointLabel::kFloor);
  EXPECT_EQ(at(ones, 21, 5), PointLabel::kCeiling);
  EXPECT_EQ(at(ones, 30, 15), PointLabel::kObject);
  EXPECT_EQ(at(ones, 32, 15), PointLabel::kObject);
  EXPECT_EQ(count(ones, PointLabel::kFloor), floor_cells + 1);
}

// A sweep over floor, a wall 3 m high and a ceiling 3.1 m above the floor, with one wall
// point 1 m up pushed back by range noise: its slope reads floor, the next one's ceiling.
// The low-ceiling rule turns that ceiling point into object (the floor one is the
// support plane's and the noise window's), and keeps the real ceiling.
TEST(FloorLabellerTest, CeilingLowerThanMinCeilingHeightAboveTheFloorBecomesObject) {
  constexpr int kCols = 10, kFloorRows = 10, kWallRows = 50, kCeilingRows = 10;
  Scan scan;
  scan.width = kCols;
  scan.height = kFloorRows + kWallRows + kCeilingRows;
  for (int row = 0; row < scan.height; ++row) {
    for (int col = 0; col < kCols; ++col) {
      const float y = 0.1f * (col - kCols / 2);
      Eigen::Vector3f p(2.0f + 0.3f * row, y, -0.5f);  // floor
      if (row >= kFloorRows + kWallRows) {
        p = Eigen::Vector3f(5.8f - 0.3f * (row - kFloorRows - kWallRows), y, 2.6f);
      } else if (row >= kFloorRows) {
        p = Eigen::Vector3f(6.0f, y, -0.5f + 0.06f * (row - kFloorRows + 1));
      }
      scan.points.push_back(p);
      scan.valid.push_back(1);
    }
  }
  constexpr int kPushedRow = 25, kCol = 4;
  scan.points[kPushedRow * kCols + kCol].x() += 0.5f;
  const auto labels = [&](double min_ceiling_height_m) {
    FloorLabeller::Params p;
    p.noise_window = 0;
    p.min_ceiling_height_m = min_ceiling_height_m;
    Result<LabelGrid> l = FloorLabeller(p).Label(scan);
    EXPECT_TRUE(l.ok()) << l.status().ToString();
    return l.ok() ? *l : LabelGrid(scan.size(), PointLabel::kInvalid);
  };
  const auto at = [](const LabelGrid& l, int row, int col) { return l[row * kCols + col]; };
  const auto count = [](const LabelGrid& l, PointLabel label) {
    return std::count(l.begin(), l.end(), label);
  };
  ASSERT_DOUBLE_EQ(FloorLabeller::Params{}.min_ceiling_height_m, 2.0);
  const LabelGrid paper = labels(0);
  ASSERT_EQ(at(paper, kPushedRow, kCol), PointLabel::kFloor);
  ASSERT_EQ(at(paper, kPushedRow + 1, kCol), PointLabel::kCeiling);
  const int real_ceiling = static_cast<int>(count(paper, PointLabel::kCeiling)) - 1;
  ASSERT_GE(real_ceiling, kCols * (kCeilingRows - 2));
  const LabelGrid low_ceiling = labels(2.0);
  EXPECT_EQ(at(low_ceiling, kPushedRow + 1, kCol), PointLabel::kObject);
  EXPECT_EQ(at(low_ceiling, kPushedRow, kCol), PointLabel::kFloor);
  EXPECT_EQ(count(low_ceiling, PointLabel::kCeiling), real_ceiling);
  EXPECT_EQ(count(low_ceiling, PointLabel::kFloor), count(paper, PointLabel::kFloor));
  // A ceiling 3.1 m above the floor is "low" under a 3.5 m bound: every ceiling point goes.
  EXPECT_EQ(count(labels(3.5), PointLabel::kCeiling), 0);
  // Without floor points the bound is the scanner's own height: the ceiling, above it,
  // stays; the pushed pair, at the scanner's height, 0.46 m up, stays too (above it).
  Scan no_floor = scan;
  for (int i = 0; i < kFloorRows * kCols; ++i) {
    no_floor.valid[i] = 0;
    no_floor.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  }
  FloorLabeller::Params p;
  p.noise_window = 0;
  Result<LabelGrid> without_floor = FloorLabeller(p).Label(no_floor);
  ASSERT_TRUE(without_floor.ok());
  EXPECT_GE(count(*without_floor, PointLabel::kCeiling), real_ceiling);
}

TEST(FloorLabellerParamsTest, DefaultsAreThePapersAndValidateNamesTheField) {
  const FloorLabeller::Params p;
  EXPECT_DOUBLE_EQ(p.tau.degrees(), 20.0);
  EXPECT_TRUE(p.Validate().ok());
  auto message = [](auto mutate) {
    FloorLabeller::Params q;
    mutate(q);
    const Status st = q.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    return st.message();
  };
  EXPECT_NE(message([](auto& q) { q.tau = Degrees(0); }).find("tau"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.tau = Degrees(90); }).find("tau"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.tau = Degrees(-5); }).find("tau"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.min_step_m = -0.01; }).find("min_step_m"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.min_step_m = std::nan(""); }).find("min_step_m"),
            std::string::npos);
  EXPECT_NE(message([](auto& q) { q.max_step_rows = 0; }).find("max_step_rows"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.noise_window = -1; }).find("noise_window"), std::string::npos);
  EXPECT_NE(message([](auto& q) { q.min_ceiling_height_m = -1; }).find("min_ceiling_height_m"),
            std::string::npos);
  FloorLabeller::Params bad;
  bad.max_step_rows = 0;
  EXPECT_EQ(FloorLabeller(bad).Label(TwoPointColumn(0)).status().code(),
            StatusCode::kInvalidArgument);
  // The refinements are off by default, and their fields are checked.
  EXPECT_TRUE(std::isinf(p.max_foot_rise_m));
  EXPECT_EQ(p.ground_planes.tile_rows, 0);
  EXPECT_NE(message([](auto& q) { q.max_foot_rise_m = -0.1; }).find("max_foot_rise_m"),
            std::string::npos);
  EXPECT_NE(message([](auto& q) { q.max_foot_rise_m = std::nan(""); }).find("max_foot_rise_m"),
            std::string::npos);
  EXPECT_NE(message([](auto& q) { q.ground_planes.tile_rows = -1; }).find("tile_rows"),
            std::string::npos);
  auto planes = [&](auto mutate) {
    return message([&](auto& q) {
      q.ground_planes.tile_rows = 4;
      mutate(q.ground_planes);
    });
  };
  EXPECT_NE(planes([](auto& g) { g.tile_cols = 0; }).find("tile_cols"), std::string::npos);
  EXPECT_NE(planes([](auto& g) { g.max_residual_m = 0; }).find("max_residual_m"),
            std::string::npos);
  EXPECT_NE(planes([](auto& g) { g.max_residual_m = std::nan(""); }).find("max_residual_m"),
            std::string::npos);
  EXPECT_NE(planes([](auto& g) { g.min_points = 2; }).find("min_points"), std::string::npos);
  EXPECT_NE(planes([](auto& g) { g.max_gradient = -1; }).find("max_gradient"), std::string::npos);
}

TEST(FloorLabellerParamsTest, KittiPresetIsThePapersTauWithTheRefinements) {
  const FloorLabeller::Params k = FloorLabeller::Params::KittiHdl64();
  EXPECT_TRUE(k.Validate().ok());
  EXPECT_DOUBLE_EQ(k.tau.degrees(), 20.0);
  EXPECT_DOUBLE_EQ(k.min_step_m, 0.3);
  EXPECT_DOUBLE_EQ(k.max_foot_rise_m, 0.15);
  EXPECT_EQ(k.ground_planes.tile_rows, 4);
  EXPECT_EQ(k.ground_planes.tile_cols, 32);
  EXPECT_DOUBLE_EQ(k.ground_planes.max_residual_m, 0.3);
}

TEST(FloorLabellerTest, RejectsScansThatFailValidateWithItsMessage) {
  const FloorLabeller labeller{FloorLabeller::Params{}};
  const Scan good = TwoPointColumn(0.0);
  ASSERT_TRUE(labeller.Label(good).ok());
  std::vector<Scan> bad(7, good);
  bad[0].width = 0;                                                // not organized
  bad[1].points.pop_back();                                        // points do not fill the grid
  bad[2].valid.push_back(1);                                       // flags do not match
  bad[3].points[1].x() = std::numeric_limits<float>::quiet_NaN();  // valid but NaN
  bad[4].points[0] = Eigen::Vector3f(2000.0f, 0.0f, 0.0f);         // beyond 1000 m
  bad[5].pose.orientation.coeffs().setZero();
  bad[6].points[0].z() = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < bad.size(); ++k) {
    const Result<LabelGrid> labels = labeller.Label(bad[k]);
    ASSERT_FALSE(labels.ok()) << k;
    EXPECT_EQ(labels.status().code(), StatusCode::kInvalidArgument) << k;
    EXPECT_EQ(labels.status().message(), bad[k].Validate().message()) << k;
  }
  // NaN in an invalid cell is fine: such cells hold NaN by convention.
  Scan holes = good;
  holes.valid[1] = 0;
  holes.points[1].setConstant(std::numeric_limits<float>::quiet_NaN());
  Result<LabelGrid> labels = labeller.Label(holes);
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ((*labels)[1], PointLabel::kInvalid);
  EXPECT_EQ((*labels)[0], PointLabel::kObject);  // isolated: no slope
}

TEST(FloorLabellerTest, SlopeSectorsAreThePapers) {
  // alpha in [-pi/2, 3pi/2): floor below tau, ceiling above pi - tau, object between.
  const FloorLabeller labeller{PaperRule()};
  const struct {
    double alpha_deg;
    PointLabel expected;
  } cases[] = {
      {-85, PointLabel::kFloor},   {-30, PointLabel::kFloor},   {0, PointLabel::kFloor},
      {19, PointLabel::kFloor},    {21, PointLabel::kObject},   {90, PointLabel::kObject},
      {159, PointLabel::kObject},  {161, PointLabel::kCeiling}, {180, PointLabel::kCeiling},
      {200, PointLabel::kCeiling}, {265, PointLabel::kCeiling}};
  for (const auto& c : cases) {
    const Result<LabelGrid> labels = labeller.Label(TwoPointColumn(c.alpha_deg * kPi / 180));
    ASSERT_TRUE(labels.ok());
    // The upper point looks down at the lower; the lowest point of the sweep takes the
    // same slope from its upper neighbour.
    EXPECT_EQ((*labels)[1], c.expected) << c.alpha_deg;
    EXPECT_EQ((*labels)[0], c.expected) << c.alpha_deg;
  }
  FloorLabeller::Params wide = PaperRule();
  wide.tau = Degrees(30);
  EXPECT_EQ((*FloorLabeller(wide).Label(TwoPointColumn(25 * kPi / 180)))[1], PointLabel::kFloor);
}

TEST(FloorLabellerTest, ShortStepsAreSkippedUntilMinStep) {
  // Three points up a column: 2 cm up a wall (a short, steep step), then 30 cm along
  // the floor direction. With min_step 5 cm the top point's neighbour is the bottom one.
  Scan s;
  s.width = 1;
  s.height = 3;
  s.points = {Eigen::Vector3f(2.0f, 0.0f, -0.5f), Eigen::Vector3f(2.3f, 0.0f, -0.5f),
              Eigen::Vector3f(2.3f, 0.0f, -0.48f)};
  s.valid = {1, 1, 1};
  FloorLabeller::Params p = PaperRule();
  Result<LabelGrid> labels = FloorLabeller(p).Label(s);
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ((*labels)[2], PointLabel::kFloor);  // slope to row 0: atan(0.02 / 0.3) = 3.8 deg
  p.min_step_m = 0.01;
  labels = FloorLabeller(p).Label(s);
  EXPECT_EQ((*labels)[2], PointLabel::kObject);  // slope to row 1: 90 deg
  // No neighbour within max_step_rows far enough: the farthest one seen decides.
  p.min_step_m = 1.0;
  labels = FloorLabeller(p).Label(s);
  EXPECT_EQ((*labels)[2], PointLabel::kFloor);
  p.max_step_rows = 1;
  labels = FloorLabeller(p).Label(s);
  EXPECT_EQ((*labels)[2], PointLabel::kObject);
}

TEST(FloorLabellerTest, MatchesTheTranscribedRuleOnSyntheticScans) {
  const Scan demo = DemoScan(0, 2006);
  ExpectMatchesReference(demo, FloorLabeller::Params{}, "demo 0");
  ExpectMatchesReference(DemoScan(5, 9, 0.3), FloorLabeller::Params{}, "demo 5, 30% dropout");
  ExpectMatchesReference(DemoScan(2, 3, 0.05, 181, 250), FloorLabeller::Params{}, "181 x 250");
  FloorLabeller::Params p;
  p.min_step_m = 0.0;
  ExpectMatchesReference(demo, p, "min_step 0");
  p.min_step_m = 0.2;
  p.max_step_rows = 4;
  ExpectMatchesReference(demo, p, "min_step 0.2, max 4 rows");
  p = FloorLabeller::Params{};
  p.tau = Degrees(10);
  p.level_with_pose = false;
  ExpectMatchesReference(demo, p, "tau 10, unlevelled");
}

// Three sweeps, a metre apart across, each from the floor at 2 m up to a point at 3 m
// whose slope from it is 11 deg (floor by the paper), then what lies above that point.
Scan FootColumns() {
  Scan s;
  s.width = 3;
  s.height = 3;
  const float y[3] = {0.0f, 1.0f, 2.0f};
  // Row 0: floor at r = 2. Row 1: 0.2 m higher at r = 3 (cols 0, 2) or 0.1 m (col 1).
  // Row 2: a wall 0.3 m above row 1 (cols 0, 1), or more floor farther out (col 2).
  const float rise[3] = {0.2f, 0.1f, 0.2f};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      float x = 2.0f, z = -1.0f;
      if (row >= 1) {
        x = 3.0f;
        z += rise[col];
      }
      if (row == 2 && col < 2) z += 0.3f;  // straight up
      if (row == 2 && col == 2) {
        x = 4.0f;
        z += 0.1f;
      }
      s.points.emplace_back(x, y[col], z);
      s.valid.push_back(1);
    }
  }
  return s;
}

TEST(FloorLabellerTest, FootOfObjectsRisesAtMostMaxFootRise) {
  const Scan s = FootColumns();
  FloorLabeller::Params p = PaperRule();
  const LabelGrid paper = *FloorLabeller(p).Label(s);
  for (int col = 0; col < 3; ++col) EXPECT_EQ(paper[s.Index(1, col)], PointLabel::kFloor) << col;
  p.max_foot_rise_m = 0.15;
  const LabelGrid feet = *FloorLabeller(p).Label(s);
  EXPECT_EQ(feet[s.Index(1, 0)], PointLabel::kObject);  // 0.2 m up, a wall above: a foot
  EXPECT_EQ(feet[s.Index(1, 1)], PointLabel::kFloor);   // only 0.1 m up
  EXPECT_EQ(feet[s.Index(1, 2)], PointLabel::kFloor);   // floor continues above
  for (int i = 0; i < s.size(); ++i) {
    if (i != s.Index(1, 0)) {
      EXPECT_EQ(feet[i], paper[i]) << i;
    }
  }
  p.max_foot_rise_m = 0.25;
  EXPECT_EQ((*FloorLabeller(p).Label(s))[s.Index(1, 0)], PointLabel::kFloor);
}

TEST(FloorLabellerTest, FootRuleMatchesItsTranscription) {
  FloorLabeller::Params p;
  p.max_foot_rise_m = 0.05;
  ExpectMatchesReference(DemoScan(0, 2006), p, "demo 0, foot 0.05");
  ExpectMatchesReference(DemoScan(5, 9, 0.3), p, "demo 5, 30% dropout, foot 0.05");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (auto [width, height] : {std::pair{7, 60}, {9, 40}, {37, 60}, {16, 1}}) {
    Scan s;
    s.width = width;
    s.height = height;
    for (int i = 0; i < s.width * s.height; ++i) {
      const bool valid = rng() % 4 != 0;
      s.valid.push_back(valid);
      s.points.push_back(valid ? Eigen::Vector3f(u(rng), u(rng), u(rng))
                               : Eigen::Vector3f::Constant(std::nanf("")));
    }
    p.min_step_m = 1.0;
    p.max_step_rows = 5;
    p.max_foot_rise_m = 0.3;
    ExpectMatchesReference(s, p, "random, foot 0.3, " + std::to_string(width));
  }
}

// A scanner 3 m above flat ground, 40 rings from -45 to -10 deg over a quarter turn,
// and a box 0.5 m high whose top spans 6..9 m in range over columns 20..30: the rings
// that would meet the ground there meet the box's front face or its top instead.
struct BoxScene {
  Scan scan;
  std::vector<uint8_t> top, ground;  // per cell
};

BoxScene MakeBoxScene() {
  BoxScene b;
  constexpr int kCols = 64, kRows = 40;
  constexpr double kHeight = 3.0, kTop = 0.5, kNear = 6.0, kFar = 9.0;
  b.scan.width = kCols;
  b.scan.height = kRows;
  for (int row = 0; row < kRows; ++row) {
    const double t = std::tan((45.0 - 35.0 * row / (kRows - 1)) * kPi / 180);  // down slope
    for (int col = 0; col < kCols; ++col) {
      const double az = (-45.0 + 90.0 * col / (kCols - 1)) * kPi / 180;
      double r = kHeight / t, z = -kHeight;  // on the ground
      bool top = false;
      if (col >= 20 && col <= 30 && r >= kNear) {
        if (kNear * t <= kHeight - kTop) {
          r = (kHeight - kTop) / t;  // passes over the front edge
          if (r <= kFar) {
            z = kTop - kHeight;
            top = true;
          } else {
            r = kHeight / t;  // and over the box: the ground behind
          }
        } else {
          r = kNear;  // the front face
          z = -kNear * t;
        }
      }
      b.scan.points.emplace_back(static_cast<float>(r * std::cos(az)),
                                 static_cast<float>(r * std::sin(az)), static_cast<float>(z));
      b.scan.valid.push_back(1);
      b.top.push_back(top);
      b.ground.push_back(z == -kHeight);
    }
  }
  return b;
}

TEST(FloorLabellerTest, GroundPlanesRejectFloorHighAboveTheGround) {
  const BoxScene b = MakeBoxScene();
  auto fractions = [&](const FloorLabeller::Params& p) {
    const LabelGrid labels = *FloorLabeller(p).Label(b.scan);
    int top = 0, top_floor = 0, ground = 0, ground_floor = 0;
    for (int i = 0; i < b.scan.size(); ++i) {
      const bool floor = labels[i] == PointLabel::kFloor;
      top += b.top[i], top_floor += b.top[i] && floor;
      ground += b.ground[i], ground_floor += b.ground[i] && floor;
    }
    EXPECT_GT(top, 50);
    return std::pair{static_cast<double>(top_floor) / top,
                     static_cast<double>(ground_floor) / ground};
  };
  FloorLabeller::Params p;
  const auto [paper_top, paper_ground] = fractions(p);
  EXPECT_GT(paper_top, 0.8);  // level: the paper's rule calls the top floor
  EXPECT_GT(paper_ground, 0.99);
  p.ground_planes.tile_rows = 4;
  p.ground_planes.tile_cols = 16;
  const auto [planes_top, planes_ground] = fractions(p);
  EXPECT_EQ(planes_top, 0.0);
  EXPECT_GT(planes_ground, 0.99);
  // A band wider than the box keeps it.
  p.ground_planes.max_residual_m = 0.6;
  EXPECT_GT(fractions(p).first, 0.8);
}

// The foot and ground-plane refinements (the noise labels, which take ceiling away too,
// are tested apart).
TEST(FloorLabellerTest, RefinementsOnlyTakeFloorAway) {
  FloorLabeller::Params refined = PaperRule();
  refined.max_foot_rise_m = 0.05;
  refined.ground_planes.tile_rows = 8;
  refined.ground_planes.tile_cols = 16;
  refined.ground_planes.max_residual_m = 0.05;
  for (const Scan& s : {DemoScan(0, 2006), DemoScan(3, 7, 0.2), MakeBoxScene().scan}) {
    const LabelGrid paper = *FloorLabeller(PaperRule()).Label(s);
    const LabelGrid labels = *FloorLabeller(refined).Label(s);
    int changed = 0;
    for (int i = 0; i < s.size(); ++i) {
      if (labels[i] == paper[i]) continue;
      ++changed;
      ASSERT_EQ(paper[i], PointLabel::kFloor) << i;
      ASSERT_EQ(labels[i], PointLabel::kObject) << i;
    }
    EXPECT_GT(changed, 0);
  }
}

TEST(FloorLabellerTest, MatchesTheTranscribedRuleOnRandomGrids) {
  // Random points, random holes, odd widths (lanes left over), a tilted pose.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  // Heights below max_step_rows, below twice it and above it take different paths
  // through the upward search of the bottom rows.
  for (auto [width, height] : {std::pair{1, 60}, {7, 60}, {8, 10}, {9, 40}, {37, 60}, {16, 1}}) {
    Scan s;
    s.width = width;
    s.height = height;
    s.pose.orientation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized());
    for (int i = 0; i < s.width * s.height; ++i) {
      const bool valid = rng() % 4 != 0;
      s.valid.push_back(valid);
      s.points.push_back(valid ? Eigen::Vector3f(u(rng), u(rng), u(rng))
                               : Eigen::Vector3f::Constant(std::nanf("")));
    }
    FloorLabeller::Params p;
    p.min_step_m = 1.0;
    p.max_step_rows = 5;
    const std::string name = std::to_string(width) + " x " + std::to_string(height);
    ExpectMatchesReference(s, p, "random " + name);
    ExpectMatchesReference(s, FloorLabeller::Params{}, "random default " + name);
    // Far-enough neighbours rare: the farthest-seen and upward fallbacks decide.
    p.min_step_m = 4.5;
    p.max_step_rows = 3;
    ExpectMatchesReference(s, p, "random fallbacks " + name);
    p.min_step_m = 7.0;
    p.max_step_rows = 40;
    ExpectMatchesReference(s, p, "random long fallbacks " + name);
  }
}

TEST(FloorLabellerTest, LevellingUndoesAPitchedMount) {
  // A scanner pitched 30 deg down sees the flat floor slope by 30 deg in its own frame.
  SyntheticScene scene;
  SyntheticScanner::Params sp;
  sp.range_noise_sigma_m = 0.005;
  const Pose pose = ScannerPoseOnFloor(scene.floor, {0, 0}, 0.8, Degrees(0), Degrees(30));
  Result<SyntheticScan> s = SyntheticScanner(sp).Capture(scene, pose, 4);
  ASSERT_TRUE(s.ok());
  auto floor_recall = [&](bool level) {
    FloorLabeller::Params p;
    p.level_with_pose = level;
    const LabelGrid labels = *FloorLabeller(p).Label(s->scan);
    int floor = 0, n = 0;
    for (int i = 0; i < s->scan.size(); ++i) {
      if (!s->scan.IsValid(i)) continue;
      ++n;
      floor += labels[i] == PointLabel::kFloor;
    }
    return static_cast<double>(floor) / n;
  };
  const double levelled = floor_recall(true), raw = floor_recall(false);
  std::printf("pitched 30 deg: floor recall levelled %.4f, unlevelled %.4f\n", levelled, raw);
  EXPECT_GT(levelled, 0.98);
  EXPECT_LT(raw, levelled - 0.2);
}

TEST(FloorLabellerTest, YawDoesNotChangeLabels) {
  Scan a = DemoScan(1, 5);
  Scan b = a;
  b.pose.orientation = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) * a.pose.orientation;
  const FloorLabeller labeller{FloorLabeller::Params{}};
  const LabelGrid la = *labeller.Label(a), lb = *labeller.Label(b);
  int differ = 0;
  for (size_t i = 0; i < la.size(); ++i) differ += la[i] != lb[i];
  EXPECT_LE(differ, 2);  // float rounding of the rotated radius only
}

}  // namespace
}  // namespace silhouette
