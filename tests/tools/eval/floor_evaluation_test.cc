// The floor section of `silhouette-eval range` (tools/eval/floor_evaluation.h): the
// generated-scan protocol on a hand-made scan, counts summed (not averaged) over scans, a
// small run on generated rooms and the SemanticKITTI scan, a missing KITTI scan, and the
// markdown table.
#include "tools/eval/floor_evaluation.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>

namespace silhouette::eval {
namespace {

TEST(ScoreGeneratedScanTest, CountsOnlyCellsWithAReturn) {
  // Eight cells: (kind, valid, label).
  SyntheticScan s;
  s.scan.width = 4;
  s.scan.height = 2;
  const SurfaceKind F = SurfaceKind::kFloor, W = SurfaceKind::kWall, O = SurfaceKind::kObject,
                    C = SurfaceKind::kCeiling, N = SurfaceKind::kNone;
  s.kind = {F, F, F, W, O, C, N, F};
  s.scan.valid = {1, 1, 1, 1, 1, 1, 0, 0};
  s.scan.points.assign(8, Eigen::Vector3f(1, 0, 0));
  const PointLabel fl = PointLabel::kFloor, ob = PointLabel::kObject, ce = PointLabel::kCeiling,
                   in = PointLabel::kInvalid;
  // Cell 7 has no return although its kind says floor (outside the scanner's contract):
  // no-return cells are not points, so it is no false negative.
  const LabelGrid labels = {fl, fl, ob, fl, ob, ce, in, in};
  Result<FloorScore> score = ScoreGeneratedScan(s, labels);
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  EXPECT_EQ(score->true_positives, 2);   // cells 0, 1
  EXPECT_EQ(score->false_negatives, 1);  // cell 2
  EXPECT_EQ(score->false_positives, 1);  // cell 3, a wall
  EXPECT_EQ(score->ignored, 0);
  EXPECT_NEAR(score->precision(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(score->recall(), 2.0 / 3.0, 1e-12);

  EXPECT_FALSE(ScoreGeneratedScan(s, LabelGrid(7, fl)).ok());
}

TEST(FloorCaseTest, PrecisionAndRecallComeFromSummedCounts) {
  FloorScore a, b;
  a.true_positives = 90, a.false_positives = 10, a.false_negatives = 0;  // P 0.9, R 1
  b.true_positives = 1, b.false_positives = 9, b.false_negatives = 9;    // P 0.1, R 0.1
  FloorCase c;
  c.AddScan(a, 1000, 2.0);
  c.AddScan(b, 500, 4.0);
  EXPECT_EQ(c.scans, 2);
  EXPECT_EQ(c.points, 1500);
  EXPECT_EQ(c.score.true_positives, 91);
  EXPECT_EQ(c.score.false_positives, 19);
  EXPECT_EQ(c.score.false_negatives, 9);
  // Summed: 91 / 110 and 91 / 100; the mean of the per-scan figures would be 0.5 and 0.55.
  EXPECT_NEAR(c.score.precision(), 91.0 / 110.0, 1e-12);
  EXPECT_NEAR(c.score.recall(), 0.91, 1e-12);
  const double p = 91.0 / 110.0, r = 0.91;
  EXPECT_NEAR(c.score.f1(), 2 * p * r / (p + r), 1e-12);
  EXPECT_NEAR(c.ms_per_scan, 3.0, 1e-12);
}

FloorEvalOptions SmallOptions() {
  FloorEvalOptions o;
  o.data_dir = SILHOUETTE_SHARED_DATA;
  o.scans_per_shape = 2;
  o.points_per_line = 181;
  o.lines = 250;
  o.objects = 3;
  o.kitti_repeats = 1;
  o.threads = 2;
  return o;
}

class FloorEvaluationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<sim::MeshCatalog> catalog = sim::MeshCatalog::LoadSharedData(SILHOUETTE_SHARED_DATA);
    ASSERT_TRUE(catalog.ok()) << catalog.status().ToString();
    catalog_.emplace(std::move(catalog).value());
  }
  std::optional<sim::MeshCatalog> catalog_;
};

// Known figures of this small run (SmallOptions(); seeded, the same with 1 and 2 threads,
// checked below): per case the points scored, the summed TP / FP / FN (P, R and F1 follow
// from them) and the points left out (KITTI's unlabelled and vegetation floor points).
TEST_F(FloorEvaluationTest, SmallRunGivesEveryCaseItsKnownCounts) {
  Result<FloorReport> r = RunFloorEvaluation(*catalog_, SmallOptions(), {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->kitti_missing.empty()) << r->kitti_missing;
  ASSERT_EQ(r->cases.size(), 5u);  // flat, tilted, uneven; KITTI preset and paper
  struct Known {
    const char* name;
    int scans, points, tp, fp, fn, ignored;
  };
  const Known known[] = {
      {"generated, flat floor", 2, 90500, 38717, 424, 360, 0},
      {"generated, tilted floor", 2, 90500, 40881, 381, 354, 0},
      {"generated, uneven floor", 2, 90500, 39684, 419, 351, 0},
      // Every point of the scan is scored.
      {"SemanticKITTI 000000", 1, 123389, 80733, 957, 1343, 7006},
      {"SemanticKITTI 000000", 1, 123389, 78398, 1245, 3678, 6621},
  };
  for (size_t i = 0; i < r->cases.size(); ++i) {
    const FloorCase& c = r->cases[i];
    SCOPED_TRACE(c.name + " / " + c.labeller);
    EXPECT_EQ(c.name, known[i].name);
    EXPECT_EQ(c.scans, known[i].scans);
    EXPECT_EQ(c.points, known[i].points);
    EXPECT_EQ(c.score.true_positives, known[i].tp);
    EXPECT_EQ(c.score.false_positives, known[i].fp);
    EXPECT_EQ(c.score.false_negatives, known[i].fn);
    EXPECT_EQ(c.score.ignored, known[i].ignored);
    EXPECT_GE(c.ms_per_scan, 0);
  }
  EXPECT_EQ(r->cases[3].labeller, "KittiHdl64()");
  EXPECT_EQ(r->cases[4].labeller, "Params{} (paper)");

  // The counts depend on the seed alone, not on the number of threads.
  FloorEvalOptions one = SmallOptions();
  one.threads = 1;
  Result<FloorReport> serial = RunFloorEvaluation(*catalog_, one, {});
  ASSERT_TRUE(serial.ok()) << serial.status().ToString();
  ASSERT_EQ(serial->cases.size(), r->cases.size());
  for (size_t i = 0; i < r->cases.size(); ++i) {
    EXPECT_EQ(serial->cases[i].score.true_positives, r->cases[i].score.true_positives);
    EXPECT_EQ(serial->cases[i].score.false_positives, r->cases[i].score.false_positives);
    EXPECT_EQ(serial->cases[i].score.false_negatives, r->cases[i].score.false_negatives);
  }

  const std::string md = FormatFloorMarkdown(*r);
  EXPECT_NE(md.find("### Floor labelling against ground truth"), std::string::npos) << md;
  EXPECT_NE(md.find("| data | labeller | scans | points | TP | FP | FN | precision | recall | F1 "
                    "| target F1 | ms/scan |"),
            std::string::npos)
      << md;
  for (const char* row :
       {"| generated, flat floor | Params{} (paper) | 2 |", "| generated, tilted floor |",
        "| generated, uneven floor |", "| SemanticKITTI 000000 | KittiHdl64() | 1 | 123389 |",
        "| SemanticKITTI 000000 | Params{} (paper) |",
        "| Patchwork++ | - | - | - | - | - | 0.991 | 0.978 | 0.984 |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
}

TEST_F(FloorEvaluationTest, MissingKittiScanIsReportedNotAnError) {
  FloorEvalOptions o = SmallOptions();
  o.scans_per_shape = 1;
  o.kitti_scan = "no_such_folder/000000";
  Result<FloorReport> r = RunFloorEvaluation(*catalog_, o, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->cases.size(), 3u);
  EXPECT_NE(r->kitti_missing.find("no_such_folder/000000.bin"), std::string::npos)
      << r->kitti_missing;
  const std::string md = FormatFloorMarkdown(*r);
  EXPECT_NE(md.find("SemanticKITTI rows left out"), std::string::npos) << md;
  EXPECT_EQ(md.find("| Patchwork++ |"), std::string::npos) << md;
}

TEST(FloorEvalOptionsTest, BadFieldsAreNamed) {
  FloorEvalOptions o = SmallOptions();
  o.scans_per_shape = 0;
  const Status s = o.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("scans_per_shape"), std::string::npos) << s.message();
  o = SmallOptions();
  o.kitti_labeller.labeller.min_step_m = -1;
  EXPECT_NE(o.Validate().message().find("kitti_labeller"), std::string::npos);
}

}  // namespace
}  // namespace silhouette::eval
