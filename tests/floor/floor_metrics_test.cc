#include "silhouette/floor/floor_metrics.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace silhouette {
namespace {

constexpr PointLabel F = PointLabel::kFloor, O = PointLabel::kObject, C = PointLabel::kCeiling,
                     I = PointLabel::kInvalid;

// SemanticKITTI's raw label: instance id in the upper 16 bits, class in the lower.
uint32_t Raw(uint32_t cls, uint32_t instance = 0) { return instance << 16 | cls; }

TEST(FloorMetricsTest, CountsAHandMadeExampleByTheProtocol) {
  // Ground truth: 5 ground (road 40, sidewalk 48 with an instance id, terrain 72,
  // parking 44, lane marking 60), 3 ignored (unlabelled 0, outlier 1, vegetation 70), 3
  // other (car 10, building 50, pole 80).
  const std::vector<uint32_t> truth = {Raw(40), Raw(48, 7), Raw(72), Raw(44), Raw(60), Raw(0),
                                       Raw(1),  Raw(70),    Raw(10), Raw(50), Raw(80)};
  const std::vector<PointLabel> labels = {F, F, O, I, F,  // ground: TP TP FN FN TP
                                          F, O, F,        // ignored: 2 labelled floor
                                          F, C, O};       // other: FP, then right
  Result<FloorScore> s = ScoreFloor(labels, truth);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->true_positives, 3);
  EXPECT_EQ(s->false_negatives, 2);  // the object and the invalid ground point
  EXPECT_EQ(s->false_positives, 1);  // the car; vegetation and unlabelled do not count
  EXPECT_EQ(s->ignored, 2);
  EXPECT_DOUBLE_EQ(s->precision(), 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(s->recall(), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(s->f1(), 2.0 * 0.75 * 0.6 / (0.75 + 0.6));
}

TEST(FloorMetricsTest, IgnoreRulesAndMaskAreParameters) {
  const std::vector<uint32_t> truth = {Raw(40), Raw(70), Raw(70), Raw(10)};
  const std::vector<PointLabel> labels = {F, F, F, F};
  // Vegetation counted against precision (Patchwork++'s protocol with vegetation).
  FloorProtocol with_vegetation;
  with_vegetation.ignored_classes = {0, 1};
  Result<FloorScore> s = ScoreFloor(labels, truth, with_vegetation);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->false_positives, 3);
  EXPECT_DOUBLE_EQ(s->precision(), 0.25);
  // Vegetation as ground.
  FloorProtocol vegetation_ground;
  vegetation_ground.ground_classes = {40, 70};
  vegetation_ground.ignored_classes = {};
  s = ScoreFloor(labels, truth, vegetation_ground);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->true_positives, 3);
  EXPECT_EQ(s->false_positives, 1);
  // Without the mask the instance bits make the class unknown: not ground.
  FloorProtocol no_mask;
  no_mask.class_mask = 0xFFFFFFFFu;
  s = ScoreFloor({F}, {Raw(40, 3)}, no_mask);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->true_positives, 0);
  EXPECT_EQ(s->false_positives, 1);
  // Classes beyond any table size are looked up too.
  FloorProtocol large;
  large.ground_classes = {5000};
  large.class_mask = 0xFFFFFFFFu;
  s = ScoreFloor({F, O}, {5000, 5000}, large);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->true_positives, 1);
  EXPECT_EQ(s->false_negatives, 1);
}

TEST(FloorMetricsTest, UndefinedRatiosAreZeroAndErrorsNameTheCause) {
  Result<FloorScore> s = ScoreFloor({O, O}, {Raw(10), Raw(50)});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->precision(), 0.0);
  EXPECT_EQ(s->recall(), 0.0);
  EXPECT_EQ(s->f1(), 0.0);

  Result<FloorScore> bad = ScoreFloor({F}, {Raw(40), Raw(40)});
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  FloorProtocol overlap;
  overlap.ignored_classes = {0, 72};
  EXPECT_NE(overlap.Validate().message().find("ignored_classes"), std::string::npos);
  EXPECT_EQ(ScoreFloor({F}, {Raw(72)}, overlap).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
