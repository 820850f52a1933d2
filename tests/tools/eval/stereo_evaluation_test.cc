// The stereo evaluation's own code: the fused rule's fit on hand-made candidates,
// VisibleExtent on a drawn square, the options' refusals, and RunStereoEvaluation on a
// tiny set of the shared catalogue (two objects, one condition step, one room each).
#include "tools/eval/stereo_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tools/eval/stereo_fused_fit.h"
#include "tools/eval/stereo_losses.h"
#include "tools/eval/stereo_truth.h"

namespace silhouette::eval {
namespace {

StereoCandidate Candidate(int model, double error_p, double colour, double shape) {
  StereoCandidate c;
  c.model = model;
  c.measured = true;
  c.rule_error_p = error_p;
  c.colour_similarity = colour;
  c.shape_similarity = shape;
  return c;
}

// Colour names the true class; scale and shape point to the other one; the object-free
// pair's best candidate agrees in colour only half.
std::vector<FitPair> ColourDecidesPairs() {
  std::vector<FitPair> pairs;
  for (int k = 0; k < 4; ++k) {
    FitPair p;
    p.true_model = k % 2;
    p.candidates = {Candidate(p.true_model, 25, 0.98, 0.3),
                    Candidate(1 - p.true_model, 0, 0.55, 0.9)};
    pairs.push_back(p);
  }
  FitPair none;
  none.true_model = -1;
  none.candidates = {Candidate(0, 20, 0.5, 0.5)};
  pairs.push_back(none);
  return pairs;
}

// Fused-rule Params with these weights and threshold, the rest the defaults.
StereoRecogniser::Params FusedParams(double scale, double colour, double shape, double min_score) {
  StereoRecogniser::Params p;
  p.rule = StereoRule::kFused;
  p.weight_scale = scale;
  p.weight_colour = colour;
  p.weight_shape = shape;
  p.min_score = min_score;
  return p;
}

TEST(FitFusedWeightsTest, FindsTheWeightsThatAnswerEveryPairRight) {
  const StereoRecogniser::Params base = FusedParams(0.6, 0.2, 0.2, 0.3);
  const std::vector<FitPair> pairs = ColourDecidesPairs();
  const FusedFit fit = FitFusedWeights(pairs, base);
  EXPECT_EQ(fit.pairs, 5);
  EXPECT_EQ(fit.base_correct, 0);  // scale-heavy: the wrong class, and the empty pair answered
  EXPECT_EQ(fit.correct, 5);
  EXPECT_EQ(CorrectAnswers(pairs, fit.params), 5);
  EXPECT_GT(fit.params.weight_colour, fit.params.weight_scale);
  for (const FitPair& p : pairs) EXPECT_EQ(FusedAnswer(p, fit.params), p.true_model);
  // The fields outside the grid are the base's.
  EXPECT_EQ(fit.params.max_error_p_fused, base.max_error_p_fused);
}

// Weights that already answer every pair are kept, though the grid meets others that do
// (with no weight on the scale) first.
TEST(FitFusedWeightsTest, ATieKeepsTheWeightsInUse) {
  StereoRecogniser::Params base = FusedParams(0.1, 0.8, 0.1, 0.75);
  base.error_p_scale = 20;
  base.max_error_p_fused = 30;
  const std::vector<FitPair> pairs = ColourDecidesPairs();
  ASSERT_EQ(CorrectAnswers(pairs, base), 5);
  const FusedFit fit = FitFusedWeights(pairs, base);
  EXPECT_EQ(fit.correct, 5);
  EXPECT_EQ(fit.base_correct, 5);
  EXPECT_EQ(fit.params.weight_scale, base.weight_scale);
  EXPECT_EQ(fit.params.weight_colour, base.weight_colour);
  EXPECT_EQ(fit.params.weight_shape, base.weight_shape);
  EXPECT_EQ(fit.params.error_p_scale, base.error_p_scale);
  EXPECT_EQ(fit.params.min_score, base.min_score);
}

TEST(FitFusedWeightsTest, UnmeasuredCandidatesAreNeverTheAnswer) {
  FitPair p;
  p.true_model = -1;
  StereoCandidate c = Candidate(0, 0, 1, 1);
  c.measured = false;
  p.candidates = {c};
  EXPECT_EQ(FusedAnswer(p, StereoRecogniser::Params{}), -1);
}

// Each reason a true class can lose for, at the first stage it fails.
TEST(ClassifyFusedLossTest, NamesTheFirstStageTheTrueClassFailed) {
  StereoRecogniser::Params p;
  p.rule = StereoRule::kFused;
  std::vector<StereoClassModel> models(2);
  models[0].train_silhouette_scale_m = 1.0;
  models[0].train_region_silhouette_scale_m = 0.8;
  models[1].train_scale_m = 0.5;  // a class stored without a silhouette scale
  auto unmeasured = [](std::string why) {
    StereoCandidate c;
    c.model = 0;
    c.why_not = std::move(why);
    return c;
  };
  auto loss = [&](const StereoCandidate& c, int true_model = 0) {
    return ClassifyFusedLoss({Candidate(1 - true_model, 0, 1, 1), c}, models, true_model, p);
  };
  EXPECT_EQ(ClassifyFusedLoss({Candidate(1, 0, 1, 1)}, models, 0, p), FusedLoss::kColoursNotFound);
  EXPECT_EQ(loss(unmeasured("colours not in the image (pre-filter): colour_segmenter: ...")),
            FusedLoss::kColoursNotFound);
  EXPECT_EQ(loss(unmeasured("NOT_FOUND: left image: colour_segmenter: ...")),
            FusedLoss::kColoursNotFound);
  EXPECT_EQ(loss(unmeasured("NOT_FOUND: right image: colour_segmenter: ...")),
            FusedLoss::kNotInRightView);
  EXPECT_EQ(loss(unmeasured("FAILED_PRECONDITION: silhouette scale: too few rows ...")),
            FusedLoss::kNotMeasurable);

  StereoCandidate leak = Candidate(0, p.max_error_p_fused + 1, 0.9, 0.9);
  leak.silhouette_scale_m = 1.6;
  EXPECT_EQ(loss(leak), FusedLoss::kLargerThanTrained);
  StereoCandidate fragment = leak;
  fragment.silhouette_scale_m = 0.5;  // below both of the class's scales
  EXPECT_EQ(loss(fragment), FusedLoss::kSmallerThanTrained);
  StereoCandidate by_d = Candidate(1, p.max_error_p_fused + 1, 0.9, 0.9);
  by_d.scale_m = 0.9;  // no silhouette scale stored: D against trainD
  EXPECT_EQ(loss(by_d, 1), FusedLoss::kLargerThanTrained);

  StereoCandidate low = Candidate(0, 5, 0.5, 0.5);
  EXPECT_EQ(loss(low), FusedLoss::kScoreTooLow);
  StereoCandidate flat = Candidate(0, 5, 0.99, 0.9);
  flat.flat = true;
  EXPECT_EQ(loss(flat), FusedLoss::kRefusedFlat);
  StereoCandidate beaten = Candidate(0, 5, 0.99, 0.9);
  beaten.accepted = true;
  EXPECT_EQ(loss(beaten), FusedLoss::kAnotherClassFirst);
  EXPECT_STREQ(FusedLossName(FusedLoss::kLargerThanTrained), "larger than trained");
}

TEST(VisibleExtentTest, FrontoParallelSquareIsItsDiagonal) {
  StereoCalibration c;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  c.baseline_m = 0.1;
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  mask(cv::Rect(100, 100, 101, 101)).setTo(255);
  cv::Mat1f disparity(480, 640, 25.0f);  // Z = 500 * 0.1 / 25 = 2 m
  // 100 px at 2 m and f 500: 0.4 m a side.
  EXPECT_NEAR(VisibleExtent(mask, disparity, c), 0.4 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(VisibleExtent(mask, disparity, c, 50), 0.4 * std::sqrt(2.0), 1e-9);  // outline kept
  EXPECT_EQ(VisibleExtent(cv::Mat::zeros(480, 640, CV_8UC1), disparity, c), 0.0);
  EXPECT_EQ(VisibleExtent(mask, cv::Mat1f(480, 640, 0.0f), c), 0.0);
}

TEST(StereoEvalOptionsTest, RefusesAFitOnTheTestSplit) {
  StereoEvalOptions o;
  o.data_dir = "/nonexistent";
  EXPECT_TRUE(o.Validate().ok());
  o.split = sim::StereoSplit::kTest;
  o.fit_rooms = 1;
  EXPECT_NE(o.Validate().message().find("development split only"), std::string::npos);
  o.split = sim::StereoSplit::kDevelopment;
  o.fit_rooms = 0;
  o.write_fit = "x.h";
  EXPECT_NE(o.Validate().message().find("write_fit"), std::string::npos);
  o.write_fit.clear();
  o.negatives_per_object = -1;
  EXPECT_NE(o.Validate().message().find("negatives_per_object"), std::string::npos);
}

TEST(RunStereoEvaluationTest, TinySetCountsEveryPairOnce) {
  const std::string data = SILHOUETTE_SHARED_DATA;
  if (!std::filesystem::exists(data + "/meshes_sweethome3d/catalog.tsv")) {
    GTEST_SKIP() << "no shared data at " << data;
  }
  StereoEvalOptions o;
  o.data_dir = data;
  o.objects = {"cup", "bottle"};
  o.conditions = {"illumination"};
  o.steps = 1;
  o.pairs_per_step = 1;
  o.train_pairs = 2;
  o.negatives_per_object = 1;
  o.fit_rooms = 1;
  o.threads = 2;
  o.write_fit = testing::TempDir() + "/fused_rule_fit.h";
  Result<StereoEvalReport> r = RunStereoEvaluation(o, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();  // data present: it must load and run
  EXPECT_EQ(r->test_pairs, 2);
  EXPECT_EQ(r->negative_pairs, 2);
  ASSERT_EQ(r->tables.size(), 3u);
  for (const RuleTable& t : r->tables) {
    SCOPED_TRACE(t.rule);
    EXPECT_EQ(t.overall.total(), 2);
    EXPECT_EQ(t.negatives.total(), 2);
    EXPECT_EQ(t.cells.size(), 2u);
  }
  // This pipeline's figures on this tiny set (rendering and recognition are seeded): a
  // change of either shows here. Fused: both objects right, both empty rooms "none";
  // the thesis rule answers neither object.
  auto outcome = [&](int table) {
    const RuleTable& t = r->tables[table];
    return std::vector<int>{t.overall.correct, t.overall.false_positive, t.overall.false_negative,
                            t.negatives.correct, t.negatives.false_positive};
  };
  EXPECT_EQ(outcome(0), (std::vector<int>{0, 0, 2, 2, 0}));  // thesis
  EXPECT_EQ(outcome(1), (std::vector<int>{2, 0, 0, 2, 0}));  // fused
  // Shape context answers whenever some class's colours segment anything: a speck in one
  // empty room is answered too (the same with g++ and clang since the rooms' colours are
  // drawn in a fixed order, tools/sim/stereo_scenes.cc).
  EXPECT_EQ(outcome(2), (std::vector<int>{2, 0, 0, 1, 1}));
  // Known scale errors of the same run (median over both pairs, in %), to 1e-4 relative:
  // the silhouette scale's and D's.
  EXPECT_NEAR(r->silhouette_scale_overall.median_percent, 4.7360942, 4.7360942 * 1e-4);
  EXPECT_NEAR(r->scale_overall.median_percent, 80.944251, 80.944251 * 1e-4);
  EXPECT_EQ(r->training_examples.at("cup"), 2);
  EXPECT_EQ(r->training_examples.at("bottle"), 2);
  // Both objects stand within 2 m at the base step: every pair counts for the scale.
  EXPECT_EQ(r->silhouette_scale_overall.pairs, 2);
  EXPECT_EQ(r->scale_overall.pairs, 2);
  EXPECT_EQ(r->silhouette_scale_overall.measured, 2);
  EXPECT_EQ(r->scale_overall.measured, 2);
  ASSERT_TRUE(r->fitted);
  EXPECT_EQ(r->fused_fit.pairs, 4);  // one validation room per positive and per negative
  // The weights in use answer all four validation pairs, so the fit keeps them.
  EXPECT_EQ(r->fused_fit.base_correct, 4);
  EXPECT_EQ(r->fused_fit.correct, 4);
  std::ifstream header(o.write_fit);
  std::stringstream text;
  text << header.rdbuf();
  EXPECT_NE(text.str().find("inline constexpr FusedRuleWeights kFusedRule = {"), std::string::npos);
  EXPECT_NE(text.str().find("--fit-rooms 1"), std::string::npos);
  // Every positive pair the fused rule missed has one reason; those it answered with
  // another class are counted among them.
  int lost = 0, lost_wrong = 0;
  for (int k = 0; k < kFusedLosses; ++k) {
    lost += r->fused_losses[k];
    lost_wrong += r->fused_losses_false_positive[k];
  }
  EXPECT_EQ(lost, r->tables[1].overall.false_positive + r->tables[1].overall.false_negative);
  EXPECT_EQ(lost_wrong, r->tables[1].overall.false_positive);
  int object_free = 0;
  for (const auto& [name, n] : r->fused_object_free_answers) object_free += n;
  EXPECT_EQ(object_free, r->tables[1].negatives.false_positive);
  const std::string md = FormatStereoMarkdown(*r, o);
  EXPECT_NE(md.find("Where the fused rule is lost: 0 of 2 positive pairs"), std::string::npos);
  EXPECT_NE(md.find("development split"), std::string::npos);
  EXPECT_NE(md.find("rooms without their object"), std::string::npos);
}

}  // namespace
}  // namespace silhouette::eval
