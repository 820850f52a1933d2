// The pieces of `silhouette-eval range` that compute numbers: ground-truth labelling of
// contours, the cut-away of Fig. 9, test metrics against a brute-force AUC, the
// occlusion summary and the plots.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "silhouette/detect/segmenter.h"
#include "tools/eval/range_dataset.h"
#include "tools/eval/range_detection.h"
#include "tools/eval/range_evaluation.h"
#include "tools/eval/range_examples.h"
#include "tools/eval/roc_plot.h"

namespace silhouette::eval {
namespace {

// A 10 x 10 image whose every pixel shows scan point row * 10 + col.
RangeImage IdentityImage() {
  RangeImage image;
  image.point_index.create(10, 10);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) image.point_index(r, c) = r * 10 + c;
  }
  image.range_m = cv::Mat1f(10, 10, 1.0f);
  image.gray = cv::Mat1b(10, 10, uint8_t{200});
  return image;
}

Contour RectContour(int x0, int y0, int x1, int y1) {
  Contour c;
  c.points = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  c.bbox = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  c.area_px = (x1 - x0) * (y1 - y0);
  return c;
}

TEST(ContourTruthTest, FractionAndCoverageCountPixelsThroughThePointMap) {
  const RangeImage image = IdentityImage();
  std::vector<uint8_t> marked(100, 0);
  // The object: columns 2..5 of rows 0..9 (40 pixels).
  for (int r = 0; r < 10; ++r) {
    for (int c = 2; c <= 5; ++c) marked[r * 10 + c] = 1;
  }
  // A contour over columns 2..7, rows 2..5: 6 x 4 = 24 pixels, 4 x 4 = 16 of them marked.
  const ContourTruth t = MeasureContourTruth(RectContour(2, 2, 7, 5), image, marked);
  EXPECT_NEAR(t.fraction, 16.0 / 24.0, 1e-12);
  EXPECT_NEAR(t.coverage, 16.0 / 40.0, 1e-12);
  EXPECT_TRUE(t.positive());
  // Columns 5..9: 1 of 5 columns marked.
  const ContourTruth u = MeasureContourTruth(RectContour(5, 0, 9, 9), image, marked);
  EXPECT_NEAR(u.fraction, 0.2, 1e-12);
  EXPECT_FALSE(u.positive());
}

TEST(ContourTruthTest, PixelsWithoutAPointDoNotCount) {
  RangeImage image = IdentityImage();
  for (int c = 0; c < 10; ++c) image.point_index(0, c) = -1;
  std::vector<uint8_t> marked(100, 0);
  const ContourTruth none = MeasureContourTruth(RectContour(0, 0, 9, 0), image, marked);
  EXPECT_EQ(none.fraction, -1);
}

Scan ColumnScan(int n) {
  Scan scan;
  scan.width = 1;
  scan.height = n;
  for (int i = 0; i < n; ++i) {
    scan.points.emplace_back(2.0f, 0.0f, static_cast<float>(i) / (n - 1));  // z 0..1
    scan.valid.push_back(1);
  }
  return scan;
}

TEST(CutAwayTest, RemovesTheMarkedPointsBelowOrAboveTheCut) {
  for (bool below : {true, false}) {
    Scan scan = ColumnScan(101);
    std::vector<uint8_t> marked(101, 1);
    marked[0] = marked[100] = 0;  // the object spans z in [0.01, 0.99]; extent 0.98
    CutAway(scan, marked, 0.45, below);
    // Cut at z = 0.01 + 0.441 = 0.451 (from below) or 0.99 - 0.441 = 0.549 (from above).
    const double cut_z = below ? 0.451 : 0.549;
    for (int i = 0; i <= 100; ++i) {
      const double z = i / 100.0;
      const bool object = i != 0 && i != 100;
      const bool cut = object && (below ? z < cut_z : z > cut_z);
      EXPECT_EQ(scan.valid[i] != 0, !cut) << i << " below " << below;
      EXPECT_EQ(marked[i] != 0, object && !cut) << i;
      if (cut) {
        EXPECT_TRUE(std::isnan(scan.points[i].x()));
      }
    }
  }
}

TEST(CutAwayTest, ZeroFractionKeepsTheScan) {
  Scan scan = ColumnScan(11);
  std::vector<uint8_t> marked(11, 1);
  CutAway(scan, marked, 0.0, true);
  EXPECT_EQ(scan.CountValid(), 11);
  EXPECT_EQ(std::count(marked.begin(), marked.end(), 1), 11);
}

// Mann-Whitney by counting every (positive, negative) pair: independent of ComputeRoc.
double PairAuc(const std::vector<double>& s, const std::vector<int>& y) {
  double wins = 0;
  int pairs = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    for (size_t j = 0; j < s.size(); ++j) {
      if (y[i] != 1 || y[j] != 0) continue;
      ++pairs;
      wins += s[i] > s[j] ? 1.0 : s[i] == s[j] ? 0.5 : 0.0;
    }
  }
  return wins / pairs;
}

TEST(EvaluateScoresTest, AccuracyAndAucMatchAnIndependentCount) {
  const std::vector<double> scores = {2.0, 1.5, 0.2, -0.3, 0.2, -1.0, 0.9, -2.0};
  const std::vector<int> labels = {1, 1, 1, 0, 0, 0, 0, 1};
  Result<ScoreMetrics> m = EvaluateScores(scores, labels, 0.5);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_NEAR(m->auc, PairAuc(scores, labels), 1e-12);
  // >= 0.5: 2.0, 1.5 (pos, right), 0.9 (neg, wrong); below: 0.2 pos wrong, -2.0 pos
  // wrong, -0.3, 0.2, -1.0 neg right: 5 of 8.
  EXPECT_NEAR(m->accuracy, 5.0 / 8.0, 1e-12);
  EXPECT_FALSE(EvaluateScores({1.0}, {1}, 0.0).ok());  // no negative
}

TEST(FillLowestTest, MissingScoresRankBelowEveryOther) {
  int missing = 0;
  const std::vector<double> s = FillLowest({3.0, std::nullopt, -1.5, std::nullopt}, &missing);
  EXPECT_EQ(missing, 2);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0], 3.0);
  EXPECT_EQ(s[2], -1.5);
  EXPECT_LT(s[1], -1.5);
  EXPECT_LT(s[3], -1.5);
}

TEST(SummariseOcclusionTest, SharesAndLargestUnbrokenCut) {
  const std::vector<double> f = {0.0, 0.2, 0.4, 0.6};
  // Scan 0: up to 0.4; scan 1: only uncut (0.0); scan 2: never; scan 3: 0, 0.2 then again
  // at 0.6 (the unbroken run stops at 0.2).
  const std::vector<std::vector<bool>> rec = {{true, true, true, false},
                                              {true, false, false, false},
                                              {false, false, false, false},
                                              {true, true, false, true}};
  std::vector<double> share;
  double mean_max = -1;
  SummariseOcclusion(rec, f, &share, &mean_max);
  ASSERT_EQ(share.size(), 4u);
  EXPECT_NEAR(share[0], 0.75, 1e-12);
  EXPECT_NEAR(share[1], 0.5, 1e-12);
  EXPECT_NEAR(share[2], 0.25, 1e-12);
  EXPECT_NEAR(share[3], 0.25, 1e-12);
  EXPECT_NEAR(mean_max, (0.4 + 0.0 + 0.0 + 0.2) / 4, 1e-12);
}

TEST(PlotTest, DrawsSeriesInsideThePlotArea) {
  PlotSpec spec;
  spec.diagonal = true;
  Result<cv::Mat3b> img = DrawPlot(spec, {{"a", {{0, 0}, {0.1, 0.9}, {1, 1}}}});
  ASSERT_TRUE(img.ok()) << img.status().ToString();
  EXPECT_EQ(img->cols, spec.width_px);
  EXPECT_EQ(img->rows, spec.height_px);
  // The first colour (BGR 200, 60, 20) appears on the curve.
  cv::Mat1b hit;
  cv::inRange(*img, cv::Scalar(180, 40, 0), cv::Scalar(220, 80, 40), hit);
  EXPECT_GT(cv::countNonZero(hit), 100);
  spec.x_max = spec.x_min;
  EXPECT_FALSE(DrawPlot(spec, {}).ok());
}

TEST(RangeSceneTest, MarksExactlyThePersonOnAGeneratedScan) {
  Result<sim::MeshCatalog> catalog =
      sim::MeshCatalog::LoadSharedData(std::string(SILHOUETTE_SHARED_DATA));
  ASSERT_TRUE(catalog.ok()) << catalog.status().ToString();
  RangeSceneOptions options;
  options.points_per_line = 181;
  options.lines = 250;
  options.objects = 4;
  Result<RangeScan> scan = MakeRangeScan(*catalog, options, /*train=*/false, 0, 7);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  const std::vector<std::string>& test_models = PersonModels(MeshRole::kDevTest);
  EXPECT_NE(std::find(test_models.begin(), test_models.end(), scan->person_model),
            test_models.end());
  const sim::MeshModel* model = catalog->Find(scan->person_model);
  ASSERT_NE(model, nullptr);
  // The marked points span the person's height in world z (catalogue size), and stand
  // on the floor.
  const Eigen::Isometry3d world = scan->scan.scan.pose.ToIsometry();
  double lo = 1e9, hi = -1e9;
  int n = 0;
  for (int i = 0; i < scan->scan.scan.size(); ++i) {
    if (!scan->marked[i]) continue;
    ASSERT_TRUE(scan->scan.scan.IsValid(i));
    const double z = (world * scan->scan.scan.points[i].cast<double>()).z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
    ++n;
  }
  ASSERT_GT(n, 50);
  EXPECT_NEAR(hi - lo, model->size_m.z(), 0.15);
  // Segmenting the scanner's view: one contour is mostly the person and holds most of
  // it; every other contour is mostly not the person.
  const Segmenter segmenter((Segmenter::Params()));
  Result<LabelGrid> labels = segmenter.Label(scan->scan.scan);
  ASSERT_TRUE(labels.ok());
  Result<ViewSegmentation> view =
      segmenter.SegmentView(scan->scan.scan, *labels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(view.ok());
  int positives = 0;
  double best_coverage = 0;
  for (const Contour& c : view->contours) {
    const ContourTruth t = MeasureContourTruth(c, view->image, scan->marked);
    if (t.positive()) {
      ++positives;
      best_coverage = std::max(best_coverage, t.coverage);
    }
  }
  EXPECT_GE(positives, 1);
  EXPECT_GT(best_coverage, 0.6);
}

// A tiny evaluation on fixed seeds, few-shot, through RunRangeEvaluation: its figures
// pin the scene generation, the splits, the protocols and the scoring (a change to any
// of them moves them). Figures from `silhouette-eval range --points-per-line 181 --lines
// 250 --objects 4 --train-scans 6 --test-positives 6 --test-negatives 40
// --detection-scans 4 --no-basis-sweep --no-occlusion --no-floor --protocol P`.
RangeOptions TinyRun(Protocol protocol) {
  RangeOptions o;
  o.data_dir = SILHOUETTE_SHARED_DATA;
  o.scenes.points_per_line = 181;
  o.scenes.lines = 250;
  o.scenes.objects = 4;
  o.scenes.protocol = protocol;
  o.train_scans = 6;
  o.test_positives = 6;
  o.test_negatives = 40;
  o.detection_scans = 4;
  o.run_basis_sweep = false;
  o.run_occlusion = false;
  o.run_floor = false;
  o.threads = 2;
  return o;
}

const KernelRow& C7(const RangeReport& r) {
  for (const KernelRow& row : r.rows) {
    if (row.combination_name == "combined c7") return row;
  }
  ADD_FAILURE() << "no c7 row";
  return r.rows.front();
}

const DetectionRow& C7Detections(const RangeReport& r) {
  for (const DetectionRow& row : r.detections) {
    if (row.name == "c7") return row;
  }
  ADD_FAILURE() << "no c7 detection row";
  return r.detections.front();
}

TEST(RangeEvaluationRunTest, TinyWildDevRunGivesItsFigures) {
  Result<RangeReport> r = RunRangeEvaluation(TinyRun(Protocol::kWild), nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->train_scans, 6);
  EXPECT_EQ(r->train_positives, 9);
  EXPECT_EQ(r->train_negatives, 72);
  EXPECT_EQ(r->test_scans, 11);
  EXPECT_EQ(r->test_positives, 6);
  EXPECT_EQ(r->test_negatives, 40);
  EXPECT_EQ(r->test_fragment_positives, 2);
  EXPECT_NEAR(C7(*r).test_auc, 0.78333333333333344, 1e-9);
  EXPECT_NEAR(C7(*r).test_auc_whole, 0.94375, 1e-9);
  EXPECT_EQ(C7Detections(*r).scans, 4);
  EXPECT_EQ(C7Detections(*r).tp, 0);
  EXPECT_EQ(C7Detections(*r).fp, 0);
  const DetectionConditions& c = r->detection_conditions;
  EXPECT_EQ(c.scans, 4);
  EXPECT_EQ(c.one_candidate, 2);
  EXPECT_EQ(c.short_persons, 0);
  EXPECT_EQ(c.carrying, 2);
  EXPECT_EQ(c.in_contact, 2);
  EXPECT_EQ(c.occluded, 1);
  EXPECT_EQ(c.ceilings, 3);
  EXPECT_LE(c.max_floor_tilt_deg, 5.0);
  EXPECT_LE(c.max_occlusion, 0.5);
}

TEST(RangeEvaluationRunTest, TinyPaperDevRunGivesItsFigures) {
  Result<RangeReport> r = RunRangeEvaluation(TinyRun(Protocol::kPaper), nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->train_scans, 6);
  EXPECT_EQ(r->train_positives, 18);
  EXPECT_EQ(r->train_negatives, 93);
  EXPECT_EQ(r->test_scans, 8);
  EXPECT_EQ(r->test_fragment_positives, 0);
  EXPECT_NEAR(C7(*r).test_auc, 0.958333, 5e-5);
  EXPECT_EQ(C7Detections(*r).tp, 0);
  EXPECT_EQ(C7Detections(*r).fp, 0);
  const DetectionConditions& c = r->detection_conditions;
  EXPECT_EQ(c.one_candidate, 4);
  EXPECT_EQ(c.carrying + c.in_contact + c.occluded + c.short_persons, 0);
  EXPECT_EQ(c.ceilings, 4);
  EXPECT_EQ(c.max_floor_tilt_deg, 0);
}

}  // namespace
}  // namespace silhouette::eval
