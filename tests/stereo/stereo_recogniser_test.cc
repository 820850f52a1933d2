#include "silhouette/stereo/recognise/stereo_recogniser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "silhouette/stereo/recognise/stereo_example_maker.h"
#include "silhouette/stereo/scale/marked_object_match.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::DrawStereoScene;
using testing::LShapeOutline;
using testing::SquareOutline;
using Scene = testing::DrawnStereoScene;
const cv::Scalar kRed = testing::kDrawnRed;

StereoExample MustMake(const Scene& s) {
  Result<StereoExample> e = StereoExampleMaker({}).Make(s.pair, s.mask);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  return e.ok() ? *e : StereoExample{};
}

TEST(StereoRecogniserTest, TrainingMeasuresTheObjectsScale) {
  const Scene s = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 1);
  const StereoExample e = MustMake(s);
  ASSERT_EQ(e.colour.regions.size(), 1u);
  EXPECT_NEAR(e.colour.regions[0].mean(0), 200, 3);  // R of kRed
  EXPECT_NEAR(e.scale_m, s.true_scale, 0.03 * s.true_scale);
  EXPECT_GE(e.matches, 4);
  EXPECT_GT(e.boundary.size(), 100u);
}

// Two red objects of one 3D scale and different shape: errorP cannot tell them apart,
// the fused rule's silhouette comparison can (the thesis's stated weakness).
TEST(StereoRecogniserTest, FusedRuleSeparatesSimilarSizesTheThesisRuleCannot) {
  const Scene square = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 2);
  const Scene ell =
      DrawStereoScene(LShapeOutline(SquareOutline(0.3)[0].x * -2 * std::sqrt(2.0)), 1.2, kRed, 3);
  ASSERT_NEAR(square.true_scale, ell.true_scale, 1e-9);
  StereoSignature a{1, "square", {MustMake(square)}};
  StereoSignature b{2, "ell", {MustMake(ell)}};

  for (StereoRule rule : {StereoRule::kThesis, StereoRule::kFused}) {
    StereoRecogniser::Params p;
    p.rule = rule;
    const StereoRecogniser recogniser(p);
    std::vector<StereoClassModel> models = {*recogniser.Prepare(a), *recogniser.Prepare(b)};
    int fused_right = 0;
    for (uint64_t seed : {10, 11}) {
      const Scene test = DrawStereoScene(LShapeOutline(ell.true_scale), 1.0, kRed, seed, 0.8);
      Result<StereoRecognition> r = recogniser.Recognise(test.pair, models);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      ASSERT_EQ(r->candidates.size(), 2u);
      for (const StereoCandidate& c : r->candidates) {
        EXPECT_TRUE(c.measured) << c.why_not;
        EXPECT_LT(c.error_p, 3.0);  // both classes' trainD fit: same size
      }
      if (rule == StereoRule::kFused) {
        ASSERT_EQ(r->answer, 0);
        EXPECT_EQ(models[r->candidates[0].model].class_name, "ell");
        EXPECT_GT(r->candidates[0].shape_similarity, r->candidates[1].shape_similarity);
        fused_right += 1;
      }
    }
    if (rule == StereoRule::kFused) {
      EXPECT_EQ(fused_right, 2);
    }
  }
}

TEST(StereoRecogniserTest, ScaleSeparatesSameShapeAndColourAndIlluminationDoesNotMatter) {
  const Scene small = DrawStereoScene(SquareOutline(0.15), 0.8, kRed, 4);
  const Scene large = DrawStereoScene(SquareOutline(0.4), 1.6, kRed, 5);
  const StereoRecogniser recogniser({});
  std::vector<StereoClassModel> models = {*recogniser.Prepare({1, "small", {MustMake(small)}}),
                                          *recogniser.Prepare({2, "large", {MustMake(large)}})};
  for (double gain : {0.6, 1.0, 1.2}) {
    const Scene test =
        DrawStereoScene(SquareOutline(0.4), 1.3, kRed, 6, gain);  // the large one, nearer
    Result<StereoRecognition> r = recogniser.Recognise(test.pair, models);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->answer, 0) << "gain " << gain;
    EXPECT_EQ(models[r->candidates[0].model].class_name, "large");
    EXPECT_LT(r->candidates[0].error_p, 3.0);
    EXPECT_GT(r->candidates[1].error_p, 30.0);
    ASSERT_TRUE(r->measurement.has_value());
    EXPECT_NEAR(r->measurement->scale.scale_m, test.true_scale, 0.03 * test.true_scale);
    EXPECT_GT(r->times.Get("colour"), 0);
    // With only the small class of the same colour and shape, the fused rule's errorP
    // bound refuses it: colour and shape alone do not name an object of another size.
    Result<StereoRecognition> only_small = recogniser.Recognise(test.pair, {models[0]});
    ASSERT_TRUE(only_small.ok()) << only_small.status().ToString();
    EXPECT_EQ(only_small->answer, -1) << "gain " << gain;
    EXPECT_GT(only_small->candidates[0].error_p, recogniser.params().max_error_p_fused);
  }
}

TEST(StereoRecogniserTest, BadPairsGetClearStatuses) {
  const Scene train = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 7);
  const StereoRecogniser recogniser({});
  std::vector<StereoClassModel> models = {*recogniser.Prepare({1, "box", {MustMake(train)}})};

  Scene other_size = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 8);
  cv::resize(other_size.pair.right, other_size.pair.right, cv::Size(320, 240));
  other_size.pair.calibration.width = other_size.pair.calibration.height = 0;
  Result<StereoRecognition> r = recogniser.Recognise(other_size.pair, models);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("right"), std::string::npos) << r.status().message();

  Scene no_calibration = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 8);
  no_calibration.pair.calibration = StereoCalibration{};
  EXPECT_EQ(recogniser.Recognise(no_calibration.pair, models).status().code(),
            StatusCode::kInvalidArgument);

  const Scene unrectified = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 8, 1.0, 40);
  r = recogniser.Recognise(unrectified.pair, models);
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
  EXPECT_NE(r.status().message().find("unrectified"), std::string::npos) << r.status().message();

  const Scene blue = DrawStereoScene(SquareOutline(0.3), 1.2, testing::kDrawnBlue, 8);
  // No class's colours: the answer is none, every candidate saying why.
  r = recogniser.Recognise(blue.pair, models);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->answer, -1);
  ASSERT_EQ(r->candidates.size(), models.size());
  for (const StereoCandidate& c : r->candidates) {
    EXPECT_FALSE(c.measured);
    EXPECT_NE(c.why_not.find("colour"), std::string::npos) << c.why_not;
  }

  EXPECT_EQ(recogniser.Recognise(train.pair, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(recogniser.Prepare({3, "empty", {}}).status().code(), StatusCode::kInvalidArgument);
  StereoRecogniser::Params bad;
  bad.weight_scale = -1;
  EXPECT_EQ(StereoRecogniser(bad).Recognise(train.pair, models).status().code(),
            StatusCode::kInvalidArgument);
}

// The pre-filter only skips classes whose colours are absent: the answer and the scores
// of the classes it keeps are those of the full measurement.
TEST(StereoRecogniserTest, PrefilterSkipsAbsentColoursAndChangesNothingElse) {
  const Scene red = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 12);
  const Scene green = DrawStereoScene(LShapeOutline(0.4), 1.2, cv::Scalar(200, 40, 200),
                                      13);  // magenta: not in the clutter
  const Scene test = DrawStereoScene(SquareOutline(0.3), 1.0, kRed, 14, 0.9);
  StereoRecogniser::Params off;
  off.prefilter_shrink = 1;
  StereoRecogniser::Params on;
  ASSERT_GT(on.prefilter_shrink, 1);
  const StereoRecogniser full(off), filtered(on);
  std::vector<StereoClassModel> models = {*full.Prepare({1, "red", {MustMake(red)}}),
                                          *full.Prepare({2, "magenta", {MustMake(green)}})};
  Result<StereoRecognition> a = full.Recognise(test.pair, models);
  Result<StereoRecognition> b = filtered.Recognise(test.pair, models);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->answer, 0);
  ASSERT_EQ(b->answer, 0);
  EXPECT_EQ(a->candidates[0].model, b->candidates[0].model);
  EXPECT_DOUBLE_EQ(a->candidates[0].score, b->candidates[0].score);
  EXPECT_DOUBLE_EQ(a->candidates[0].error_p, b->candidates[0].error_p);
  ASSERT_FALSE(b->candidates[1].measured);
  EXPECT_NE(b->candidates[1].why_not.find("pre-filter"), std::string::npos);
  EXPECT_GT(b->times.Get("prefilter"), 0);
  EXPECT_EQ(a->times.Get("prefilter"), 0);
}

// A bar `width_m` wide and `length_m` long, at 45 degrees, centred.
std::vector<cv::Point2d> DiagonalBarOutline(double length_m, double width_m) {
  const double a = length_m / 2 / std::sqrt(2.0), b = width_m / 2 / std::sqrt(2.0);
  return {{-a - b, a - b}, {-a + b, a + b}, {a + b, -a + b}, {a - b, -a - b}};
}

// A thin part far away (a desk's edge at 8 m): a red bar 5 px wide on a grey background.
// Averaging 4 x 4 pixels would blend it with the grey into a colour that is not the
// class's; the pre-filter's samples keep it, and the measurement finds it.
TEST(StereoRecogniserTest, PrefilterKeepsAThinFarPart) {
  const Scene train = DrawStereoScene(DiagonalBarOutline(0.9, 0.04), 1.5, kRed, 17);
  const Scene test = DrawStereoScene(DiagonalBarOutline(0.9, 0.04), 4.5, kRed, 18);
  const StereoRecogniser recogniser({});
  ASSERT_GT(recogniser.params().prefilter_shrink, 1);
  const std::vector<StereoClassModel> models = {*recogniser.Prepare({1, "bar", {MustMake(train)}})};
  Result<StereoRecognition> r = recogniser.Recognise(test.pair, models);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->candidates[0].measured) << r->candidates[0].why_not;
  EXPECT_NEAR(r->candidates[0].silhouette_scale_m, test.true_scale, 0.1 * test.true_scale);
  EXPECT_EQ(r->answer, 0);
}

// A wall panel in shades of the object's red (4 px cells of brightness 0.6-1.2, each
// moved by `off_line`, BGR), `wall_d` px of disparity, beside the object and touching it
// in both views: the colours take both, as a room surface in the object's shade does.
void AddShadedPanel(Scene* s, const cv::Rect& panel, int wall_d,
                    const cv::Scalar& off_line = cv::Scalar()) {
  Result<MarkedObjectMatch> object = MatchMarkedObject(s->pair.left, s->pair.right, s->mask);
  ASSERT_TRUE(object.ok()) << object.status().ToString();
  cv::Mat cells(panel.height / 4 + 1, panel.width / 4 + 1, CV_32F);
  cv::RNG rng(5);
  rng.fill(cells, cv::RNG::UNIFORM, 0.6, 1.2);
  for (int y = panel.y; y < panel.br().y; ++y) {
    for (int x = panel.x; x < panel.br().x; ++x) {
      const float g = cells.at<float>((y - panel.y) / 4, (x - panel.x) / 4);
      const cv::Vec3b shade(cv::saturate_cast<uchar>(kRed[0] * g + off_line[0]),
                            cv::saturate_cast<uchar>(kRed[1] * g + off_line[1]),
                            cv::saturate_cast<uchar>(kRed[2] * g + off_line[2]));
      if (!s->mask.at<uchar>(y, x)) s->pair.left.at<cv::Vec3b>(y, x) = shade;
      const int xr = x - wall_d;
      if (xr >= 0 && !object->right_mask.at<uchar>(y, xr)) {
        s->pair.right.at<cv::Vec3b>(y, xr) = shade;
      }
    }
  }
}

// The object's colours join a textured wall panel of its shade: the silhouette is too
// large for the class, and only the cut by depth finds the object again.
TEST(StereoRecogniserTest, AnObjectWhoseColoursJoinAWallBehindItIsCutFreeByDepth) {
  const Scene train = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 15);
  Scene test = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 16);
  const cv::Rect box = cv::boundingRect(test.mask);
  AddShadedPanel(&test, cv::Rect(box.x + box.width / 2, box.y - 60, 260, box.height + 120), 12);

  StereoRecogniser::Params off;
  off.cut_background = false;
  const StereoRecogniser plain(off), with_cut({});
  ASSERT_TRUE(with_cut.params().cut_background);
  const std::vector<StereoClassModel> models = {*plain.Prepare({1, "box", {MustMake(train)}})};

  Result<StereoRecognition> before = plain.Recognise(test.pair, models);
  ASSERT_TRUE(before.ok()) << before.status().ToString();
  ASSERT_TRUE(before->candidates[0].measured) << before->candidates[0].why_not;
  EXPECT_GT(before->candidates[0].silhouette_scale_m, 1.3 * test.true_scale);
  EXPECT_EQ(before->answer, -1);

  Result<StereoRecognition> after = with_cut.Recognise(test.pair, models);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  const StereoCandidate& c = after->candidates[0];
  EXPECT_TRUE(c.background_cut);
  EXPECT_NEAR(c.silhouette_scale_m, test.true_scale, 0.1 * test.true_scale);
  EXPECT_EQ(after->answer, 0);
  EXPECT_GT(after->times.Get("background_cut"), 0);
  ASSERT_TRUE(after->measurement.has_value());
  const cv::Mat& found = after->measurement->left.mask;
  EXPECT_GT(cv::countNonZero(found & test.mask), 0.85 * cv::countNonZero(found | test.mask));
}

// A red square before a wall panel (`wall` of its box) in its shades moved by `off_line`,
// recognised with the cut off (`joined`) and on (`cut`).
struct CutComparison {
  Scene test;
  StereoRecogniser::Params cut_params;
  Result<StereoRecognition> joined = Status::Internal("not run");
  Result<StereoRecognition> cut = Status::Internal("not run");
};

CutComparison RecogniseBeforeAPanel(const std::function<cv::Rect(const cv::Rect&)>& wall,
                                    const cv::Scalar& off_line,
                                    const StereoRecogniser::Params& params = {}) {
  const Scene train = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 15);
  CutComparison out;
  out.test = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 16);
  AddShadedPanel(&out.test, wall(cv::boundingRect(out.test.mask)), 12, off_line);
  out.cut_params = params;
  StereoRecogniser::Params off = params;
  off.cut_background = false;
  const StereoRecogniser plain(off), with_cut(out.cut_params);
  const std::vector<StereoClassModel> models = {*plain.Prepare({1, "box", {MustMake(train)}})};
  out.joined = plain.Recognise(out.test.pair, models);
  out.cut = with_cut.Recognise(out.test.pair, models);
  return out;
}

// The wall's shades lie a little off the object's colour (3 grey levels more green,
// within the tolerance): joined to the wall, the region's colours are pulled off the
// class's; cut free, it has the object's own colours again.
TEST(StereoRecogniserTest, ARegionCutFreeOfTheWallHasItsOwnColours) {
  const CutComparison r = RecogniseBeforeAPanel(
      [](const cv::Rect& box) {
        return cv::Rect(box.x + box.width / 2, box.y - 60, 260, box.height + 120);
      },
      cv::Scalar(0, 3, 0));
  const Result<StereoRecognition>& joined = r.joined;
  ASSERT_TRUE(joined.ok()) << joined.status().ToString();
  ASSERT_TRUE(joined->candidates[0].measured) << joined->candidates[0].why_not;
  EXPECT_GT(joined->candidates[0].silhouette_scale_m, 1.3 * r.test.true_scale);
  EXPECT_LT(joined->candidates[0].colour_similarity, 0.9);

  const Result<StereoRecognition>& cut = r.cut;
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  const StereoCandidate& c = cut->candidates[0];
  ASSERT_TRUE(c.background_cut);
  EXPECT_GT(c.colour_similarity, 0.95);
  EXPECT_GT(c.colour_similarity, joined->candidates[0].colour_similarity + 0.05);
  ASSERT_TRUE(cut->measurement.has_value());
  EXPECT_GT(cut->measurement->right.colour_similarity, 0.95);
  EXPECT_EQ(cut->answer, 0);
}

// The wall's shades lie further off the object's colour (still within the tolerance):
// joined to the wall, the region's colours could not make the class accepted even at a
// perfect scale and shape. It is cut all the same, and its cut, scored on its own colours,
// must then pass the higher score a new hypothesis needs.
TEST(StereoRecogniserTest, ARegionWhoseWallPulledItsColoursOffIsCutToo) {
  const CutComparison r = RecogniseBeforeAPanel(
      [](const cv::Rect& box) {
        return cv::Rect(box.x + box.width / 2, box.y - 120, 400, box.height + 240) &
               cv::Rect(0, 0, 640, 480);
      },
      cv::Scalar(0, 5, 0));
  ASSERT_TRUE(r.joined.ok()) << r.joined.status().ToString();
  const StereoCandidate& j = r.joined->candidates[0];
  ASSERT_TRUE(j.measured) << j.why_not;
  EXPECT_GT(j.silhouette_scale_m, 1.3 * r.test.true_scale);
  // Its colours and a perfect scale and shape stay below the threshold.
  EXPECT_LT(StereoRecogniser::FusedScore(r.cut_params, 0, j.colour_similarity, 1),
            r.cut_params.min_score)
      << j.colour_similarity;

  ASSERT_TRUE(r.cut.ok()) << r.cut.status().ToString();
  const StereoCandidate& c = r.cut->candidates[0];
  ASSERT_TRUE(c.background_cut);
  EXPECT_GE(c.score, r.cut_params.other_region_min_score);
  EXPECT_EQ(r.cut->answer, 0);
  EXPECT_NEAR(c.silhouette_scale_m, r.test.true_scale, 0.1 * r.test.true_scale);
}

// The same region, but a new hypothesis must score more than its cut can: the cut is
// refused, the region stands, and nothing is answered.
TEST(StereoRecogniserTest, ACutOfARegionWhoseColoursCouldNotPassMustScoreTheOtherRegionBar) {
  StereoRecogniser::Params demanding;
  demanding.other_region_min_score = 0.999;
  const CutComparison r = RecogniseBeforeAPanel(
      [](const cv::Rect& box) {
        return cv::Rect(box.x + box.width / 2, box.y - 120, 400, box.height + 240) &
               cv::Rect(0, 0, 640, 480);
      },
      cv::Scalar(0, 5, 0), demanding);
  ASSERT_TRUE(r.joined.ok()) << r.joined.status().ToString();
  ASSERT_TRUE(r.cut.ok()) << r.cut.status().ToString();
  const StereoCandidate& j = r.joined->candidates[0];
  const StereoCandidate& c = r.cut->candidates[0];
  EXPECT_LT(StereoRecogniser::FusedScore(demanding, 0, j.colour_similarity, 1),
            demanding.min_score);
  EXPECT_FALSE(c.background_cut);
  EXPECT_DOUBLE_EQ(c.score, j.score);
  EXPECT_EQ(r.cut->answer, -1);
}

// A strip of wall in the object's shades joins it: the region is measured only a little
// larger than trained (within max_error_p_fused), and is refused, here by a stricter
// min_score. It is cut all the same, and its cut is accepted.
TEST(StereoRecogniserTest, ARegionALittleLargerThanTrainedAndRefusedIsCut) {
  StereoRecogniser::Params strict;
  strict.min_score = 0.96;
  const CutComparison r = RecogniseBeforeAPanel(
      [](const cv::Rect& box) { return cv::Rect(box.br().x - 10, box.y, 60, box.height); },
      cv::Scalar(0, 5, 0), strict);
  ASSERT_TRUE(r.joined.ok()) << r.joined.status().ToString();
  const StereoCandidate& j = r.joined->candidates[0];
  ASSERT_TRUE(j.measured) << j.why_not;
  EXPECT_GT(j.silhouette_scale_m, 1.2 * r.test.true_scale);
  EXPECT_LE(j.silhouette_error_p, strict.max_error_p_fused);
  EXPECT_FALSE(j.accepted);

  ASSERT_TRUE(r.cut.ok()) << r.cut.status().ToString();
  const StereoCandidate& c = r.cut->candidates[0];
  ASSERT_TRUE(c.background_cut);
  EXPECT_EQ(r.cut->answer, 0);
  EXPECT_NEAR(c.silhouette_scale_m, r.test.true_scale, 0.1 * r.test.true_scale);
}

// A wall panel in shades of the class's red, larger than the object and apart from it,
// is the largest region of the class's colours; the object is the next one.
TEST(StereoRecogniserTest, AnObjectSmallerThanAPanelOfItsColoursIsFound) {
  const Scene train = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 15);
  Scene test = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 16);
  const cv::Rect box = cv::boundingRect(test.mask);
  ASSERT_GT(box.x, 240);
  AddShadedPanel(&test, cv::Rect(box.x - 240, box.y - 40, 200, box.height + 80), 12);

  StereoRecogniser::Params largest_only;
  largest_only.other_regions = 0;
  const StereoRecogniser largest(largest_only), with_others({});
  ASSERT_GT(with_others.params().other_regions, 0);
  const std::vector<StereoClassModel> models = {*largest.Prepare({1, "box", {MustMake(train)}})};

  Result<StereoRecognition> panel = largest.Recognise(test.pair, models);
  ASSERT_TRUE(panel.ok()) << panel.status().ToString();
  EXPECT_EQ(panel->answer, -1);
  ASSERT_TRUE(panel->measurement.has_value());
  EXPECT_LT(cv::countNonZero(panel->measurement->left.mask & test.mask), 10);

  Result<StereoRecognition> found = with_others.Recognise(test.pair, models);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->answer, 0) << found->candidates[0].why_not;
  EXPECT_NEAR(found->candidates[0].silhouette_scale_m, test.true_scale, 0.05 * test.true_scale);
  ASSERT_TRUE(found->measurement.has_value());
  EXPECT_GT(testing::MaskIoU(found->measurement->left.mask, test.mask), 0.9);
}

// A part of the object in its colour but apart from its body (an arm beside a robot),
// `gap_px` right of the body and as tall, `width_px` wide, at the body's disparity, and
// in the object's mask.
void AddApartPart(Scene* s, int gap_px, int width_px, double z_m) {
  const cv::Rect body = cv::boundingRect(s->mask);
  const cv::Rect part(body.br().x + gap_px, body.y, width_px, body.height);
  const int d = cvRound(testing::kRigFx * testing::kRigBaselineM / z_m);
  cv::rectangle(s->pair.left, part, kRed, cv::FILLED);
  cv::rectangle(s->pair.right, part - cv::Point(d, 0), kRed, cv::FILLED);
  s->mask(part).setTo(255);
}

// A class registered with a part apart from its body: the mark's silhouette scale takes
// the part, the largest region of the class's colours (what recognition measures) does
// not. Compared with the region's scale, the body found in another pair is the class.
TEST(StereoRecogniserTest, AClassWithAPartApartFromItsBodyIsFoundByTheBodysScale) {
  Scene train = DrawStereoScene(SquareOutline(0.2), 1.2, kRed, 15);
  Scene test = DrawStereoScene(SquareOutline(0.2), 1.2, kRed, 16);
  AddApartPart(&train, 130, 20, 1.2);
  AddApartPart(&test, 130, 20, 1.2);
  const StereoExample e = MustMake(train);
  EXPECT_GT(e.silhouette_scale_m, 1.8 * test.true_scale);
  EXPECT_NEAR(e.region_silhouette_scale_m, test.true_scale, 0.05 * test.true_scale);

  StereoRecogniser::Params mark_only;
  mark_only.compare_region_scale = false;
  const StereoRecogniser marked(mark_only), with_region({});
  ASSERT_TRUE(with_region.params().compare_region_scale);
  const std::vector<StereoClassModel> models = {*marked.Prepare({1, "robot", {e}})};
  EXPECT_EQ(models[0].train_region_silhouette_scale_m, e.region_silhouette_scale_m);

  Result<StereoRecognition> refused = marked.Recognise(test.pair, models);
  ASSERT_TRUE(refused.ok()) << refused.status().ToString();
  ASSERT_TRUE(refused->candidates[0].measured) << refused->candidates[0].why_not;
  EXPECT_NEAR(refused->candidates[0].silhouette_scale_m, test.true_scale, 0.05 * test.true_scale);
  EXPECT_GT(refused->candidates[0].silhouette_error_p, marked.params().max_error_p_fused);
  EXPECT_EQ(refused->answer, -1);

  Result<StereoRecognition> found = with_region.Recognise(test.pair, models);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->answer, 0) << found->candidates[0].why_not;
  EXPECT_LT(found->candidates[0].silhouette_error_p, 3);
}

// A poster of the class's colour, size and shape painted on a textured wall passes the
// class's colour, scale and shape; only its relief tells it from the object, which
// stands before the same wall.
TEST(StereoRecogniserTest, APosterOnTheWallIsNoObjectButTheObjectBeforeItIs) {
  const Scene train = DrawStereoScene(SquareOutline(0.3), 1.2, kRed, 15);
  const Scene poster = testing::TexturedWallScene(SquareOutline(0.3), 2.4, 2.4, kRed, 21);
  const Scene object = testing::TexturedWallScene(SquareOutline(0.3), 1.2, 2.4, kRed, 21);

  StereoRecogniser::Params off;
  off.check_relief = false;
  const StereoRecogniser plain(off), with_relief({});
  ASSERT_TRUE(with_relief.params().check_relief);
  const std::vector<StereoClassModel> models = {*plain.Prepare({1, "box", {MustMake(train)}})};

  Result<StereoRecognition> unchecked = plain.Recognise(poster.pair, models);
  ASSERT_TRUE(unchecked.ok()) << unchecked.status().ToString();
  ASSERT_EQ(unchecked->answer, 0) << unchecked->candidates[0].why_not;
  EXPECT_NEAR(unchecked->candidates[0].silhouette_scale_m, poster.true_scale,
              0.1 * poster.true_scale);

  Result<StereoRecognition> refused = with_relief.Recognise(poster.pair, models);
  ASSERT_TRUE(refused.ok()) << refused.status().ToString();
  EXPECT_EQ(refused->answer, -1);
  EXPECT_TRUE(refused->candidates[0].flat);
  EXPECT_FALSE(refused->candidates[0].accepted);
  EXPECT_LT(refused->candidates[0].relief_step_fraction, 0.05);
  EXPECT_GT(refused->times.Get("relief"), 0);

  Result<StereoRecognition> found = with_relief.Recognise(object.pair, models);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->answer, 0);
  EXPECT_FALSE(found->candidates[0].flat);
  EXPECT_GT(found->candidates[0].relief_step_fraction, 0.3);
}

}  // namespace
}  // namespace silhouette

namespace silhouette {
namespace {

TEST(StereoExampleMakerTest, BoxBecomesTheObjectsMaskNotTheBox) {
  const testing::DrawnStereoScene s =
      DrawStereoScene(testing::LShapeOutline(0.5), 1.2, testing::kDrawnRed, 11);
  const cv::Rect tight = cv::boundingRect(s.mask);
  // A loose box, as a user draws one: 15 px of background on every side, and the L's
  // empty corner inside it.
  const cv::Rect loose(tight.x - 15, tight.y - 15, tight.width + 30, tight.height + 30);
  Result<cv::Mat> mask = StereoExampleMaker::MaskOfBox(s.pair.left, loose);
  ASSERT_TRUE(mask.ok()) << mask.status().ToString();
  cv::Mat box_mask = cv::Mat::zeros(s.mask.size(), CV_8UC1);
  box_mask(loose).setTo(255);
  EXPECT_GT(testing::MaskIoU(*mask, s.mask), 0.95);
  EXPECT_LT(testing::MaskIoU(box_mask, s.mask), 0.6);  // the box itself would be far off
  // Registered from the box, the pair measures the L's scale.
  const StereoExampleMaker maker((StereoExampleMaker::Params()));
  Result<StereoExample> e = maker.Make(s.pair, *mask);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_NEAR(e->silhouette_scale_m, s.true_scale, 0.05 * s.true_scale);
}

// The region of the colours within a mark: the body of an object with a part apart from
// it, the whole of one without; refusals name the problem.
TEST(StereoExampleMakerTest, TheRegionOfTheColoursInAMarkIsTheBody) {
  const testing::DrawnStereoScene square =
      DrawStereoScene(SquareOutline(0.3), 1.2, testing::kDrawnRed, 11);
  testing::DrawnStereoScene two_parts = square;
  two_parts.pair.left = square.pair.left.clone();
  two_parts.pair.right = square.pair.right.clone();
  two_parts.mask = square.mask.clone();
  AddApartPart(&two_parts, 40, 24, 1.2);
  const StereoExampleMaker maker((StereoExampleMaker::Params()));
  const StereoMeasurer measurer((StereoMeasurer::Params()));
  Result<StereoExample> whole = maker.Make(square.pair, square.mask);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  EXPECT_NEAR(whole->region_silhouette_scale_m, whole->silhouette_scale_m,
              0.02 * whole->silhouette_scale_m);

  const StereoPairPrep prep = measurer.PreparePair(two_parts.pair);
  Result<ColourSegmentation> body =
      measurer.FindInMark(two_parts.pair, whole->colour, two_parts.mask, prep);
  ASSERT_TRUE(body.ok()) << body.status().ToString();
  EXPECT_GT(testing::MaskIoU(body->mask, square.mask), 0.95);
  EXPECT_GT(body->colour_similarity, 0.9);
  Result<StereoExample> parted = maker.Make(two_parts.pair, two_parts.mask);
  ASSERT_TRUE(parted.ok()) << parted.status().ToString();
  EXPECT_GT(parted->silhouette_scale_m, 1.15 * parted->region_silhouette_scale_m);
  EXPECT_NEAR(parted->region_silhouette_scale_m, square.true_scale, 0.05 * square.true_scale);

  cv::Mat background = cv::Mat::zeros(square.mask.size(), CV_8UC1);
  background(cv::Rect(10, 400, 30, 30)).setTo(255);
  background &= ~square.mask;
  const Result<ColourSegmentation> nothing =
      measurer.FindInMark(square.pair, whole->colour, background, prep);
  EXPECT_EQ(nothing.status().code(), StatusCode::kNotFound) << nothing.status().ToString();
  const Result<ColourSegmentation> empty = measurer.FindInMark(
      square.pair, whole->colour, cv::Mat::zeros(square.mask.size(), CV_8UC1), prep);
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("mask: empty"), std::string::npos);
  const Result<ColourSegmentation> small =
      measurer.FindInMark(square.pair, whole->colour, cv::Mat::ones(10, 10, CV_8UC1), prep);
  EXPECT_EQ(small.status().code(), StatusCode::kInvalidArgument);
}

TEST(StereoExampleMakerTest, BadBoxesAreRefusedByName) {
  const testing::DrawnStereoScene s =
      DrawStereoScene(testing::SquareOutline(0.3), 1.2, testing::kDrawnRed, 12);
  EXPECT_NE(StereoExampleMaker::MaskOfBox(s.pair.left, cv::Rect(10, 10, 0, 5))
                .status()
                .message()
                .find("bbox: empty"),
            std::string::npos);
  EXPECT_NE(StereoExampleMaker::MaskOfBox(s.pair.left, cv::Rect(600, 10, 80, 50))
                .status()
                .message()
                .find("bbox: leaves"),
            std::string::npos);
  const Result<cv::Mat> whole =
      StereoExampleMaker::MaskOfBox(s.pair.left, cv::Rect(0, 0, 640, 480));
  EXPECT_EQ(whole.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(whole.status().message().find("no background"), std::string::npos);
}

}  // namespace
}  // namespace silhouette
