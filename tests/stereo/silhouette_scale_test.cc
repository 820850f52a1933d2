#include "silhouette/stereo/scale/silhouette_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "silhouette/stereo/scale/object_scale.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

constexpr double kFx = testing::kRigFx, kBaseline = testing::kRigBaselineM;

StereoCalibration Rig() { return testing::DrawnRig(); }

// A fronto-parallel rectangle of w x h metres centred on the optical axis at depth z,
// drawn in both views (the right one shifted left by the disparity and down by
// `row_shift` px); `right_cut` px of its right side hidden in the right view.
struct Masks {
  cv::Mat left, right;
};
Masks Rectangle(double w, double h, double z, int row_shift = 0, int right_cut = 0) {
  const double d = kFx * kBaseline / z;
  const int x0 = cvRound(320 - 0.5 * w * kFx / z), x1 = cvRound(320 + 0.5 * w * kFx / z);
  const int y0 = cvRound(240 - 0.5 * h * kFx / z), y1 = cvRound(240 + 0.5 * h * kFx / z);
  Masks m{cv::Mat::zeros(480, 640, CV_8UC1), cv::Mat::zeros(480, 640, CV_8UC1)};
  cv::rectangle(m.left, cv::Point(x0, y0), cv::Point(x1, y1), 255, cv::FILLED);
  const int s = cvRound(d);
  cv::rectangle(m.right, cv::Point(x0 - s, y0 + row_shift),
                cv::Point(x1 - s - right_cut, y1 + row_shift), 255, cv::FILLED);
  return m;
}

TEST(SilhouetteScaleTest, RectangleGivesItsDiagonal) {
  for (double z : {0.8, 1.5, 2.0}) {
    const Masks m = Rectangle(0.4, 0.3, z);
    Result<SilhouetteScaleMeasurement> s = SilhouetteScale({}).Measure(m.left, m.right, Rig());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    // 0.5 m diagonal; pixel rounding of the corners and the disparity: ~2 %.
    EXPECT_NEAR(s->scale_m, 0.5, 0.02 * 0.5) << "z " << z;
    EXPECT_NEAR(s->median_depth_m, z, 0.03 * z);
    EXPECT_EQ(s->row_offset_px, 0);
    EXPECT_GT(s->edges_used, 2 * 40);
  }
}

// A one-row spike of a wrong disparity on one edge (segmentation noise) does not set the
// scale: the median along the rows removes it.
TEST(SilhouetteScaleTest, SingleRowSpikeIsFilteredOut) {
  Masks m = Rectangle(0.4, 0.3, 1.5);
  const Masks clean = m;
  cv::Mat row = m.right.row(240);
  row.setTo(0);
  row.colRange(100, 330).setTo(255);  // this row's left edge 50 px off
  Result<SilhouetteScaleMeasurement> s = SilhouetteScale({}).Measure(m.left, m.right, Rig());
  Result<SilhouetteScaleMeasurement> c =
      SilhouetteScale({}).Measure(clean.left, clean.right, Rig());
  ASSERT_TRUE(s.ok() && c.ok());
  EXPECT_NEAR(s->scale_m, c->scale_m, 1e-9);
  SilhouetteScale::Params raw;
  raw.median_rows = 1;
  raw.max_depth_from_median_m = 0;
  Result<SilhouetteScaleMeasurement> r = SilhouetteScale(raw).Measure(m.left, m.right, Rig());
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->scale_m, 1.2 * c->scale_m);  // without the filters the spike sets it
}

TEST(SilhouetteScaleTest, RowShiftedRightViewIsUnrectified) {
  const Masks m = Rectangle(0.4, 0.3, 1.5, /*row_shift=*/8);
  Result<SilhouetteScaleMeasurement> s = SilhouetteScale({}).Measure(m.left, m.right, Rig());
  ASSERT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.status().message().find("unrectified"), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("8 px lower"), std::string::npos) << s.status().message();
  // Within the tolerance it is measured.
  const Masks small = Rectangle(0.4, 0.3, 1.5, /*row_shift=*/1);
  EXPECT_TRUE(SilhouetteScale({}).Measure(small.left, small.right, Rig()).ok());
}

// Masks that disagree on a rectified pair (an occluder hiding more of the object in one
// view, a region found in one view only) can line up best at a row shift. When the
// caller knows the pair is rectified (the whole scene lines up), the masks are measured
// as they are and the shift only reported.
TEST(SilhouetteScaleTest, KnownRectifiedPairIsMeasuredDespiteShiftedMasks) {
  const Masks m = Rectangle(0.4, 0.3, 1.5, /*row_shift=*/6);
  const Result<SilhouetteScaleMeasurement> refused =
      SilhouetteScale({}).Measure(m.left, m.right, Rig());
  ASSERT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  const Result<SilhouetteScaleMeasurement> s =
      SilhouetteScale({}).Measure(m.left, m.right, Rig(), /*known_rectified=*/true);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->row_offset_px, 6);
  // The rows both masks hold: 6 of ~105 fewer than the whole rectangle's.
  EXPECT_NEAR(s->scale_m, 0.5, 0.04 * 0.5);
}

TEST(SilhouetteScaleTest, DisjointViewsAndBadInputAreErrors) {
  const Masks m = Rectangle(0.4, 0.3, 1.5);
  const cv::Mat empty = cv::Mat::zeros(480, 640, CV_8UC1);
  EXPECT_EQ(SilhouetteScale({}).Measure(m.left, empty, Rig()).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(SilhouetteScale({}).Measure(m.left, cv::Mat(), Rig()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(SilhouetteScale({}).Measure(m.left, m.right, StereoCalibration{}).status().code(),
            StatusCode::kInvalidArgument);
  SilhouetteScale::Params bad;
  bad.median_rows = 4;
  const Status st = SilhouetteScale(bad).Measure(m.left, m.right, Rig()).status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("median_rows"), std::string::npos) << st.message();
}

// The farthest pair of a point set, the maximum of eq. 3.5.
TEST(SilhouetteScaleTest, FarthestPairOfPoints) {
  const std::vector<Eigen::Vector3d> points = {{0, 0, 1}, {0.3, 0, 1}, {0, 0.4, 1}, {0.1, 0.1, 1}};
  const FarthestPairResult f = FarthestPair(points);
  EXPECT_EQ(f.first, 1);
  EXPECT_EQ(f.second, 2);
  EXPECT_DOUBLE_EQ(f.distance, 0.5);
  EXPECT_EQ(FarthestPair({{0, 0, 1}}).first, -1);
}

}  // namespace
}  // namespace silhouette
