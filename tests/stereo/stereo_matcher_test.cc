#include "silhouette/stereo/match/stereo_matcher.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "silhouette/stereo/scale/object_scale.h"

namespace silhouette {
namespace {

// A 640x480 rig with a 12 cm baseline.
StereoCalibration Rig() { return {535.8, 535.8, 320.0, 240.0, 0.12, 640, 480}; }

// The box of the issue: 0.40 x 0.30 x 0.20 m, 1.5 m in front of the rig, turned so that
// its eight corners fall on distinct rows and columns.
constexpr double kBoxX = 0.40, kBoxY = 0.30, kBoxZ = 0.20;
std::vector<Eigen::Vector3d> BoxCorners() {
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(0.45, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  std::vector<Eigen::Vector3d> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d local(((k & 1) ? 0.5 : -0.5) * kBoxX, ((k & 2) ? 0.5 : -0.5) * kBoxY,
                                ((k & 4) ? 0.5 : -0.5) * kBoxZ);
    corners.push_back(turn * local + Eigen::Vector3d(0.05, -0.02, 1.5));
  }
  return corners;
}

cv::Point2d Project(const StereoCalibration& c, const Eigen::Vector3d& x, bool right) {
  const double shift = right ? c.baseline_m : 0.0;
  return {c.fx * (x.x() - shift) / x.z() + c.cx, c.fy * x.y() / x.z() + c.cy};
}

// Fills in relative_column from the bounding box of `object` (the object's own features).
void SetRelativeColumns(std::vector<CurveFeature>* features, int object) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < object; ++i) {
    lo = std::min(lo, (*features)[i].point.x);
    hi = std::max(hi, (*features)[i].point.x);
  }
  for (CurveFeature& f : *features) f.relative_column = (f.point.x - lo) / (hi - lo);
}

CurveFeature Feature(cv::Point2d p, double angle, int scale_index) {
  CurveFeature f;
  f.point = p;
  f.angle_rad = angle;
  f.scale_index = scale_index;
  f.scale = 8 << scale_index;
  return f;
}

struct Scene {
  std::vector<CurveFeature> left, right;
  std::map<int, int> truth;  // left index -> right index of the same corner
};

// The box's corners in both views (same angle and scale per corner), the right list
// reordered, plus features that must not match: left-only and right-only features on
// the object, a right feature on a corner's row with a different angle, one with the
// same angle but a negative disparity, and one that passes every gate but is worse
// than the true partner.
Scene BoxScene(const StereoCalibration& c, bool round_to_pixels = false) {
  const std::vector<Eigen::Vector3d> corners = BoxCorners();
  Scene s;
  auto at = [&](cv::Point2d p) {
    return round_to_pixels ? cv::Point2d(std::round(p.x), std::round(p.y)) : p;
  };
  for (int k = 0; k < 8; ++k) {
    s.left.push_back(Feature(at(Project(c, corners[k], false)), 0.3 + 0.35 * k, k % 5));
  }
  const int order[8] = {5, 2, 7, 0, 3, 6, 1, 4};
  for (int k : order) {
    s.truth[k] = static_cast<int>(s.right.size());
    s.right.push_back(Feature(at(Project(c, corners[k], true)), 0.3 + 0.35 * k, k % 5));
  }
  SetRelativeColumns(&s.left, 8);
  SetRelativeColumns(&s.right, 8);
  // Left-only and right-only features on the object (angles no corner has nearby rows for).
  s.left.push_back(Feature({300, 205}, 3.05, 2));
  s.left.push_back(Feature({330, 262}, 3.1, 0));
  s.right.push_back(Feature({280, 190}, 0.1, 1));
  s.right.push_back(Feature({260, 300}, 3.0, 4));
  const CurveFeature& l3 = s.left[3];
  const CurveFeature& r3 = s.right[s.truth[3]];
  CurveFeature wrong_angle = r3;
  wrong_angle.point.x -= 6;
  wrong_angle.angle_rad += 0.5;
  CurveFeature behind = r3;
  behind.point.x = l3.point.x + 5;  // negative disparity
  CurveFeature worse = r3;          // passes the gates, but its angle is further off
  worse.point.x -= 3;
  worse.angle_rad += 0.15;
  for (CurveFeature f : {wrong_angle, behind, worse}) s.right.push_back(f);
  SetRelativeColumns(&s.right, 8);
  return s;
}

double BoxDiagonal() { return std::sqrt(kBoxX * kBoxX + kBoxY * kBoxY + kBoxZ * kBoxZ); }

TEST(StereoMatcherTest, BoxCornersMatchAndGiveTheBoxScale) {
  const StereoCalibration rig = Rig();
  const Scene s = BoxScene(rig);
  const StereoMatcher matcher({});
  Result<std::vector<StereoMatch>> m = matcher.Match(s.left, s.right, rig);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->size(), 8u);
  const std::vector<Eigen::Vector3d> corners = BoxCorners();
  for (const StereoMatch& match : *m) {
    ASSERT_EQ(s.truth.count(match.left), 1u) << "distractor matched: left " << match.left;
    EXPECT_EQ(match.right, s.truth.at(match.left)) << "left " << match.left;
    EXPECT_NEAR(match.disparity, s.left[match.left].point.x - s.right[match.right].point.x, 1e-12);
    EXPECT_LT((match.point - corners[match.left]).norm(), 1e-9);
  }
  Result<ObjectScaleMeasurement> scale = ObjectScale({}).Measure(*m);
  ASSERT_TRUE(scale.ok()) << scale.status().ToString();
  EXPECT_NEAR(scale->scale_m, BoxDiagonal(), 0.01 * BoxDiagonal());
}

// Boundary pixels are integers: the scale then carries the disparity's rounding
// (~2 % of depth per pixel at 43 px); within the 3 % for 2 m and 12 cm.
TEST(StereoMatcherTest, BoxScaleOnPixelCornersWithinThreePercent) {
  const StereoCalibration rig = Rig();
  const Scene s = BoxScene(rig, /*round_to_pixels=*/true);
  Result<std::vector<StereoMatch>> m = StereoMatcher({}).Match(s.left, s.right, rig);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->size(), 8u);
  for (const StereoMatch& match : *m) EXPECT_EQ(match.right, s.truth.at(match.left));
  Result<ObjectScaleMeasurement> scale = ObjectScale({}).Measure(*m);
  ASSERT_TRUE(scale.ok()) << scale.status().ToString();
  EXPECT_NEAR(scale->scale_m, BoxDiagonal(), 0.03 * BoxDiagonal());
}

TEST(StereoMatcherTest, RelativeColumnsOfTheTwoViewsAgreeWithinTheTolerance) {
  // The premise of the default relative_column_tolerance on the rig.
  const Scene s = BoxScene(Rig());
  double worst = 0;
  for (const auto& [l, r] : s.truth) {
    worst = std::max(worst, std::abs(s.left[l].relative_column - s.right[r].relative_column));
  }
  EXPECT_LT(worst, 0.5 * StereoMatcher::Params{}.relative_column_tolerance) << worst;
}

TEST(StereoMatcherTest, RowShiftedRightViewLooksUnrectified) {
  const StereoCalibration rig = Rig();
  Scene s = BoxScene(rig);
  for (CurveFeature& f : s.right) f.point.y += 12;
  Result<std::vector<StereoMatch>> m = StereoMatcher({}).Match(s.left, s.right, rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("unrectified"), std::string::npos) << m.status().ToString();

  // No pair on a common row at all.
  std::vector<CurveFeature> left = {Feature({300, 100}, 1, 0), Feature({350, 140}, 2, 0)};
  std::vector<CurveFeature> right = {Feature({280, 120}, 1, 0), Feature({330, 160}, 2, 0)};
  m = StereoMatcher({}).Match(left, right, rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("no left/right curve-feature pair lies on the same row"),
            std::string::npos)
      << m.status().ToString();

  // Rows shared (by features that differ), matches only 12 rows apart.
  left = {Feature({300, 100}, 1, 0), Feature({350, 112}, 2, 0)};
  right = {Feature({280, 112}, 1, 0), Feature({330, 124}, 2, 0)};
  m = StereoMatcher({}).Match(left, right, rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("unrectified"), std::string::npos) << m.status().ToString();
  EXPECT_NE(m.status().message().find("median row offset of 12 px"), std::string::npos)
      << m.status().ToString();
}

TEST(StereoMatcherTest, OneToOneAndTiesGoToTheLowerIndex) {
  const StereoCalibration rig = Rig();
  // Two identical left features compete for one right feature.
  const std::vector<CurveFeature> left = {Feature({300, 200}, 1.0, 1), Feature({300, 200}, 1.0, 1),
                                          Feature({400, 260}, 2.0, 3)};
  const std::vector<CurveFeature> right = {Feature({260, 200.5}, 1.0, 1),
                                           Feature({350, 260}, 2.05, 2)};
  Result<std::vector<StereoMatch>> m = StereoMatcher({}).Match(left, right, rig);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->size(), 2u);
  EXPECT_EQ((*m)[0].left, 0);
  EXPECT_EQ((*m)[0].right, 0);
  EXPECT_EQ((*m)[1].left, 2);
  EXPECT_EQ((*m)[1].right, 1);
  EXPECT_DOUBLE_EQ((*m)[1].disparity, 50.0);
}

TEST(StereoMatcherTest, GatesRejectWhatTheyShould) {
  const StereoCalibration rig = Rig();
  const std::vector<CurveFeature> left = {Feature({300, 200}, 1.0, 1), Feature({420, 300}, 2.0, 1)};
  auto matches = [&](CurveFeature r, StereoMatcher::Params p = {}) {
    const std::vector<CurveFeature> right = {r, Feature({370, 300}, 2.0, 1)};
    Result<std::vector<StereoMatch>> m = StereoMatcher(p).Match(left, right, rig);
    EXPECT_TRUE(m.ok()) << m.status().ToString();
    return m.ok() && !m->empty() && (*m)[0].left == 0;
  };
  EXPECT_TRUE(matches(Feature({260, 201.5}, 1.0, 1)));
  EXPECT_FALSE(matches(Feature({260, 202.5}, 1.0, 1)));  // row
  EXPECT_FALSE(matches(Feature({260, 200}, 1.35, 1)));   // angle
  EXPECT_TRUE(matches(Feature({260, 200}, 1.0, 2)));     // adjacent scale
  EXPECT_FALSE(matches(Feature({260, 200}, 1.0, 3)));    // two scales apart
  EXPECT_FALSE(matches(Feature({300, 200}, 1.0, 1)));    // zero disparity
  EXPECT_FALSE(matches(Feature({-30, 200}, 1.0, 1)));    // beyond max_disparity_px
  CurveFeature far_column = Feature({260, 200}, 1.0, 1);
  far_column.relative_column = 0.15;
  EXPECT_FALSE(matches(far_column));
  StereoMatcher::Params narrow;
  narrow.max_disparity_px = 30;
  EXPECT_FALSE(matches(Feature({260, 200}, 1.0, 1), narrow));
}

TEST(StereoMatcherTest, BadInputGetsAClearStatus) {
  const StereoCalibration rig = Rig();
  const std::vector<CurveFeature> two = {Feature({300, 200}, 1, 0), Feature({350, 220}, 2, 0)};
  const StereoMatcher matcher({});
  Result<std::vector<StereoMatch>> m = matcher.Match({two[0]}, two, rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("too few curve features"), std::string::npos);
  m = matcher.Match(two, {}, rig);
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);

  std::vector<CurveFeature> bad = two;
  bad[1].point.y = std::numeric_limits<double>::quiet_NaN();
  m = matcher.Match(two, bad, rig);
  EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("right[1].point"), std::string::npos);
  bad = two;
  bad[0].angle_rad = std::numeric_limits<double>::infinity();
  m = matcher.Match(bad, two, rig);
  EXPECT_NE(m.status().message().find("left[0].angle_rad"), std::string::npos);

  StereoCalibration no_rig = rig;
  no_rig.fx = 0;
  m = matcher.Match(two, two, no_rig);
  EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("calibration.fx"), std::string::npos);
}

TEST(StereoMatcherTest, InvalidParamsAreRejected) {
  EXPECT_TRUE(StereoMatcher::Params{}.Validate().ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expect_field = [](StereoMatcher::Params p, const std::string& field) {
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << field;
    EXPECT_NE(s.message().find("stereo_matcher." + field), std::string::npos) << s.ToString();
    // Match() reports it too.
    const std::vector<CurveFeature> f = {Feature({300, 200}, 1, 0), Feature({350, 220}, 2, 0)};
    EXPECT_EQ(StereoMatcher(p).Match(f, f, Rig()).status().code(), StatusCode::kInvalidArgument);
  };
  StereoMatcher::Params p;
  p.row_tolerance_px = 0;
  expect_field(p, "row_tolerance_px");
  p = {};
  p.relative_column_tolerance = nan;
  expect_field(p, "relative_column_tolerance");
  p = {};
  p.angle_tolerance_rad = -0.1;
  expect_field(p, "angle_tolerance_rad");
  p = {};
  p.max_scale_index_difference = -1;
  expect_field(p, "max_scale_index_difference");
  p = {};
  p.min_disparity_px = 0;
  expect_field(p, "min_disparity_px");
  p = {};
  p.max_disparity_px = 0.5;
  expect_field(p, "max_disparity_px");
  p = {};
  p.min_features = 0;
  expect_field(p, "min_features");
}

}  // namespace
}  // namespace silhouette
