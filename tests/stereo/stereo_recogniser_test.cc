#include "silhouette/stereo/recognise/stereo_recogniser.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "silhouette/stereo/recognise/stereo_example_maker.h"

namespace silhouette {
namespace {

constexpr double kFx = 525, kBaseline = 0.12;

StereoCalibration Rig() {
  StereoCalibration c;
  c.fx = c.fy = kFx;
  c.cx = 320;
  c.cy = 240;
  c.baseline_m = kBaseline;
  c.width = 640;
  c.height = 480;
  return c;
}

// A flat object facing the rig at depth z: its outline (metres, object centred on the
// optical axis, y down) drawn into both views, the right one shifted by fx B / z; a
// cluttered background of other colours. Returns the pair and the left mask.
struct Scene {
  StereoPair pair;
  cv::Mat mask;
  double true_scale = 0;  // max pairwise distance of the outline's corners, m
};

Scene Draw(const std::vector<cv::Point2d>& outline_m, double z, const cv::Scalar& bgr,
           uint64_t seed, double gain = 1.0, int right_row_shift = 0) {
  Scene s;
  s.pair.calibration = Rig();
  const double d = kFx * kBaseline / z;
  auto background = [&](cv::Mat& img) {
    img = cv::Mat(480, 640, CV_8UC3, cv::Scalar(180, 180, 180));
    std::mt19937_64 r(seed);  // the same clutter in both views (far: no disparity)
    std::uniform_int_distribution<int> xx(0, 600), yy(0, 440), ww(10, 60);
    const cv::Scalar clutter[] = {{200, 40, 40}, {40, 160, 40}, {30, 200, 220}};
    for (int i = 0; i < 12; ++i) {
      cv::rectangle(img, cv::Rect(xx(r), yy(r), ww(r), ww(r)), clutter[i % 3], cv::FILLED);
    }
  };
  background(s.pair.left);
  background(s.pair.right);
  std::vector<cv::Point> left, right;
  for (const cv::Point2d& p : outline_m) {
    const double u = 320 + kFx * p.x / z, v = 240 + kFx * p.y / z;
    left.emplace_back(cvRound(u), cvRound(v));
    right.emplace_back(cvRound(u - d), cvRound(v) + right_row_shift);
  }
  const cv::Scalar shaded = bgr * gain;
  cv::fillPoly(s.pair.left, std::vector<std::vector<cv::Point>>{left}, shaded);
  cv::fillPoly(s.pair.right, std::vector<std::vector<cv::Point>>{right}, shaded);
  s.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::fillPoly(s.mask, std::vector<std::vector<cv::Point>>{left}, cv::Scalar(255));
  for (size_t i = 0; i < outline_m.size(); ++i) {
    for (size_t j = i + 1; j < outline_m.size(); ++j) {
      s.true_scale = std::max(s.true_scale, cv::norm(outline_m[i] - outline_m[j]));
    }
  }
  return s;
}

std::vector<cv::Point2d> Square(double side) {
  const double h = side / 2;
  return {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
}
// An L-shape whose largest corner distance is `diagonal`.
std::vector<cv::Point2d> LShape(double diagonal) {
  const double a = diagonal / std::sqrt(2.0) / 2;
  return {{-a, -a}, {0, -a}, {0, 0}, {a, 0}, {a, a}, {-a, a}};
}

const cv::Scalar kRed(30, 30, 200);  // BGR

StereoExample MustMake(const Scene& s) {
  Result<StereoExample> e = StereoExampleMaker({}).Make(s.pair, s.mask);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  return e.ok() ? *e : StereoExample{};
}

TEST(StereoRecogniserTest, TrainingMeasuresTheObjectsScale) {
  const Scene s = Draw(Square(0.3), 1.2, kRed, 1);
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
  const Scene square = Draw(Square(0.3), 1.2, kRed, 2);
  const Scene ell = Draw(LShape(Square(0.3)[0].x * -2 * std::sqrt(2.0)), 1.2, kRed, 3);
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
      const Scene test = Draw(LShape(ell.true_scale), 1.0, kRed, seed, 0.8);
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
  const Scene small = Draw(Square(0.15), 0.8, kRed, 4);
  const Scene large = Draw(Square(0.4), 1.6, kRed, 5);
  const StereoRecogniser recogniser({});
  std::vector<StereoClassModel> models = {
      *recogniser.Prepare({1, "small", {MustMake(small)}}),
      *recogniser.Prepare({2, "large", {MustMake(large)}})};
  for (double gain : {0.6, 1.0, 1.2}) {
    const Scene test = Draw(Square(0.4), 1.3, kRed, 6, gain);  // the large one, nearer
    Result<StereoRecognition> r = recogniser.Recognise(test.pair, models);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->answer, 0) << "gain " << gain;
    EXPECT_EQ(models[r->candidates[0].model].class_name, "large");
    EXPECT_LT(r->candidates[0].error_p, 3.0);
    EXPECT_GT(r->candidates[1].error_p, 30.0);
    ASSERT_TRUE(r->measurement.has_value());
    EXPECT_NEAR(r->measurement->scale.scale_m, test.true_scale, 0.03 * test.true_scale);
    EXPECT_GT(r->times.Get("colour"), 0);
  }
}

TEST(StereoRecogniserTest, BadPairsGetClearStatuses) {
  const Scene train = Draw(Square(0.3), 1.2, kRed, 7);
  const StereoRecogniser recogniser({});
  std::vector<StereoClassModel> models = {*recogniser.Prepare({1, "box", {MustMake(train)}})};

  Scene other_size = Draw(Square(0.3), 1.2, kRed, 8);
  cv::resize(other_size.pair.right, other_size.pair.right, cv::Size(320, 240));
  other_size.pair.calibration.width = other_size.pair.calibration.height = 0;
  Result<StereoRecognition> r = recogniser.Recognise(other_size.pair, models);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("right"), std::string::npos) << r.status().message();

  Scene no_calibration = Draw(Square(0.3), 1.2, kRed, 8);
  no_calibration.pair.calibration = StereoCalibration{};
  EXPECT_EQ(recogniser.Recognise(no_calibration.pair, models).status().code(),
            StatusCode::kInvalidArgument);

  const Scene unrectified = Draw(Square(0.3), 1.2, kRed, 8, 1.0, 40);
  r = recogniser.Recognise(unrectified.pair, models);
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
  EXPECT_NE(r.status().message().find("unrectified"), std::string::npos) << r.status().message();

  const Scene blue = Draw(Square(0.3), 1.2, cv::Scalar(220, 120, 0), 8);
  r = recogniser.Recognise(blue.pair, models);
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound) << r.status().ToString();

  EXPECT_EQ(recogniser.Recognise(train.pair, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(recogniser.Prepare({3, "empty", {}}).status().code(), StatusCode::kInvalidArgument);
  StereoRecogniser::Params bad;
  bad.weight_scale = -1;
  EXPECT_EQ(StereoRecogniser(bad).Recognise(train.pair, models).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
