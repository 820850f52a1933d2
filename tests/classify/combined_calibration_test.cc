#include "silhouette/classify/combined_calibration.h"

#include <gtest/gtest.h>

#include <cmath>

namespace silhouette {
namespace {

TEST(CombinedCalibrationTest, MarginsSumEachDescriptorsScoreLessItsThreshold) {
  Result<std::vector<double>> m =
      CombinedMargins({{1.0, 2.0, NAN}, {0.5, -1.0, 3.0}}, {0.25, -0.5});
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->size(), 3u);
  EXPECT_DOUBLE_EQ((*m)[0], (1.0 - 0.25) + (0.5 + 0.5));
  EXPECT_DOUBLE_EQ((*m)[1], (2.0 - 0.25) + (-1.0 + 0.5));
  EXPECT_TRUE(std::isnan((*m)[2]));  // no score of the first descriptor
  EXPECT_EQ(CombinedMargins({{1.0}, {1.0, 2.0}}, {0, 0}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(CombinedMargins({{1.0}}, {0, 0}).status().code(), StatusCode::kInvalidArgument);
}

TEST(CombinedCalibrationTest, ThresholdLetsTheTargetShareOfNegativesThrough) {
  // 1000 negatives at -10.0 .. -0.01 (step 0.01), positives spread around -1.
  std::vector<double> negatives, positives;
  for (int i = 1; i <= 1000; ++i) negatives.push_back(-0.01 * i);
  for (int i = 0; i < 100; ++i) positives.push_back(-2.0 + 0.02 * i);
  CombinedCalibrationParams p;
  p.target_fp_rate = 0.005;  // 5 of 1000 may pass: -0.01 .. -0.05
  p.max_threshold = 0.0;     // the paper's margin as the bound
  Result<CombinedCalibration> c = CalibrateCombined(positives, negatives, p);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_NEAR(c->threshold, -0.055, 1e-9);  // midway between the 5th and 6th highest
  EXPECT_DOUBLE_EQ(c->cv_fp_rate, 0.005);
  EXPECT_DOUBLE_EQ(c->expected_recall, 0.02);  // -0.04 and -0.02
  EXPECT_EQ(c->positives, 100);
  EXPECT_EQ(c->negatives, 1000);
  EXPECT_DOUBLE_EQ(c->target_fp_rate, 0.005);
}

TEST(CombinedCalibrationTest, FewNegativesPutItJustAboveTheHighestAndNeverAboveTheBound) {
  CombinedCalibrationParams p;  // 0.2 %: with 3 negatives none may pass
  Result<CombinedCalibration> c = CalibrateCombined({-0.5, 1.0}, {-3, -2, -1.5}, p);
  ASSERT_TRUE(c.ok());
  EXPECT_GT(c->threshold, -1.5);
  EXPECT_LT(c->threshold, -1.4999);
  EXPECT_DOUBLE_EQ(c->cv_fp_rate, 0.0);
  EXPECT_DOUBLE_EQ(c->expected_recall, 1.0);
  // A negative above the bound (-1 by default): the bound keeps the threshold there.
  ASSERT_EQ(p.max_threshold, -1.0);
  c = CalibrateCombined({-0.5, 1.0}, {-3, 0.4}, p);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->threshold, -1.0);
  EXPECT_DOUBLE_EQ(c->cv_fp_rate, 0.5);
  EXPECT_DOUBLE_EQ(c->expected_recall, 1.0);
  // At the paper's 0 the positive at -0.5 falls below it.
  p.max_threshold = 0.0;
  c = CalibrateCombined({-0.5, 1.0}, {-3, 0.4}, p);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->threshold, 0.0);
  EXPECT_DOUBLE_EQ(c->expected_recall, 0.5);
}

TEST(CombinedCalibrationTest, RefusesMissingClassesAndBadParams) {
  CombinedCalibrationParams p;
  EXPECT_EQ(CalibrateCombined({}, {1.0}, p).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(CalibrateCombined({1.0}, {NAN}, p).status().code(), StatusCode::kInvalidArgument);
  p.target_fp_rate = 1.0;
  Result<CombinedCalibration> c = CalibrateCombined({1.0}, {0.0}, p);
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(c.status().message().rfind("target_fp_rate", 0), 0u);
}

}  // namespace
}  // namespace silhouette
