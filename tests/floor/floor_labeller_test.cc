#include "silhouette/floor/floor_labeller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "silhouette/synth/demo_scenes.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

// REFERENCE.md A.1 and the header transcribed as plainly as possible, in double with
// atan2: the labeller's vectorised search must give the same labels. Points whose label
// hangs on rounding (a candidate within 1e-5 relative of min_step, two equally far
// fallback neighbours, alpha within 1e-4 rad of a sector boundary) are marked
// `ambiguous` and not compared.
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
      const Eigen::Vector2d lower = cylindrical(direction < 0 ? neighbour : i);
      const Eigen::Vector2d upper = cylindrical(direction < 0 ? i : neighbour);
      const double dr = upper.x() - lower.x(), dz = upper.y() - lower.y();
      double alpha = std::atan2(dz, dr);
      if (alpha < -kPi / 2) alpha += 2 * kPi;  // into [-pi/2, 3pi/2)
      if (std::abs(alpha - tau) < 1e-4 || std::abs(alpha - (kPi - tau)) < 1e-4) ambiguous = true;
      if (dr == 0 && dz == 0) ambiguous = true;  // no slope at all
      out.labels[i] = alpha < tau          ? PointLabel::kFloor
                      : alpha <= kPi - tau ? PointLabel::kObject
                                           : PointLabel::kCeiling;
      out.ambiguous[i] = ambiguous;
    }
  }
  return out;
}

// Labels must equal the reference except at ambiguous points, which must be rare.
void ExpectMatchesReference(const Scan& scan, const FloorLabeller::Params& p,
                            const std::string& what) {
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
  FloorLabeller::Params bad;
  bad.max_step_rows = 0;
  EXPECT_EQ(FloorLabeller(bad).Label(TwoPointColumn(0)).status().code(),
            StatusCode::kInvalidArgument);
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
  const FloorLabeller labeller{FloorLabeller::Params{}};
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
  FloorLabeller::Params wide;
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
  FloorLabeller::Params p;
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
