#include "silhouette/descriptors/eigen_css.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "tests/descriptors/test_shapes.h"

namespace silhouette {
namespace {

using testing::Ellipse;
using testing::KimiaContour;
using testing::Star;
using testing::Transformed;

double RelativeError(const FeatureVector& reference, const FeatureVector& other) {
  return (reference - other).norm() / reference.norm();
}

FeatureVector MustCompute(const EigenCssDescriptor& d, const std::vector<cv::Point2f>& c) {
  Result<FeatureVector> x = d.Compute(c);
  EXPECT_TRUE(x.ok()) << x.status().ToString();
  return x.ok() ? *x : FeatureVector::Zero(d.dimension());
}

int CrossingsAt(const cv::Mat1f& css, int level) { return cv::countNonZero(css.row(level)); }

struct NamedContour {
  std::string name;
  std::vector<cv::Point2f> points;
  bool pixel;  // a border-following contour (staircase), else a smooth analytic one
};

// Smooth stars (even and odd point counts) and the first silhouette of each Kimia class.
std::vector<NamedContour> InvarianceShapes() {
  std::vector<NamedContour> shapes = {{"star5x400", Star(5, 0.3, 400), false},
                                      {"star4x97", Star(4, 0.35, 97), false}};
  for (int cls = 1; cls <= 9; ++cls) {
    std::vector<cv::Point2f> c = KimiaContour(cls, 1);
    EXPECT_GT(c.size(), 100u) << "Kimia class " << cls << " unreadable";
    if (!c.empty()) shapes.push_back({"kimia" + std::to_string(cls), std::move(c), true});
  }
  return shapes;
}

TEST(EigenCssTest, FeatureIs200DimensionalAndFinite) {
  EigenCssDescriptor d({});
  EXPECT_EQ(d.dimension(), 200);
  const FeatureVector x = MustCompute(d, Star(5, 0.3, 400));
  EXPECT_EQ(x.size(), 200);
  EXPECT_TRUE(x.allFinite());
  EXPECT_GT(x.norm(), 0);
  EXPECT_TRUE((x.array() >= 0).all());  // moduli and sums of a non-negative image
}

TEST(EigenCssTest, ConvexShapesHaveAnEmptyCssImage) {
  EigenCssDescriptor d({});
  for (const auto& c : {Ellipse(50, 50, 360), Ellipse(60, 30, 400), Ellipse(90, 30, 251),
                        Star(5, 0.02, 400)}) {  // 0.02 < 1/26: a convex star
    Result<cv::Mat1f> css = d.CssImage(c);
    ASSERT_TRUE(css.ok()) << css.status().ToString();
    EXPECT_EQ(cv::countNonZero(*css), 0);
    EXPECT_EQ(MustCompute(d, c).norm(), 0.0);  // c and r~ all zero
  }
}

TEST(EigenCssTest, ConcavitiesGiveTwoCrossingsEachAtLowSigmaThatVanishLater) {
  EigenCssDescriptor d({});
  for (int arms : {3, 5, 7}) {
    Result<cv::Mat1f> css = d.CssImage(Star(arms, 0.3, 500));
    ASSERT_TRUE(css.ok()) << css.status().ToString();
    EXPECT_EQ(CrossingsAt(*css, 0), 2 * arms) << arms << " arms";
    EXPECT_EQ(CrossingsAt(*css, 5), 2 * arms) << arms << " arms";
    // Smoothing removes the concavities: the top level is convex.
    EXPECT_EQ(CrossingsAt(*css, css->rows - 1), 0) << arms << " arms";
  }
  // Deeper concavities survive more smoothing.
  auto last_level = [&](double amplitude) {
    cv::Mat1f css = *d.CssImage(Star(5, amplitude, 500));
    int last = -1;
    for (int l = 0; l < css.rows; ++l) {
      if (CrossingsAt(css, l) > 0) last = l;
    }
    return last;
  };
  EXPECT_LT(last_level(0.1), last_level(0.3));
  EXPECT_LT(last_level(0.3), last_level(0.6));
}

// Rotation, scale, translation and a reversal that keeps the start point change only
// round-off: the feature is a function of the binary CSS image, and no curvature sign
// outside the dead zone flips. Measured: 0 difference on all 11 shapes (tolerance 1e-9).
// A cyclic shift of the input (and std::reverse, which also moves the start) moves the
// arc-length samples along the curve: measured <= 1.1% on smooth stars, <= 5.3% on pixel
// contours (tolerances 2% and 7%), against >= 14.6% between the closest two different
// shapes (DistinctShapesDiffer).
TEST(EigenCssTest, InvariantToRotationScaleTranslationStartAndDirection) {
  EigenCssDescriptor d({});
  for (const NamedContour& shape : InvarianceShapes()) {
    SCOPED_TRACE(shape.name);
    const std::vector<cv::Point2f>& c = shape.points;
    const FeatureVector x = MustCompute(d, c);
    ASSERT_GT(x.norm(), 0);
    for (double degrees : {30.0, 90.0, 137.0}) {
      EXPECT_LE(RelativeError(x, MustCompute(d, Transformed(c, degrees, 1.0, {0, 0}))), 1e-9)
          << degrees << " deg";
    }
    for (double scale : {0.5, 3.0}) {
      EXPECT_LE(RelativeError(x, MustCompute(d, Transformed(c, 0, scale, {0, 0}))), 1e-9)
          << "scale " << scale;
    }
    EXPECT_LE(RelativeError(x, MustCompute(d, Transformed(c, 0, 1.0, {1000, -250}))), 1e-9);
    EXPECT_LE(RelativeError(x, MustCompute(d, Transformed(c, 137, 3.0, {-40, 7}))), 1e-9);

    std::vector<cv::Point2f> reversed = c;
    std::reverse(reversed.begin() + 1, reversed.end());  // same start, other direction
    EXPECT_LE(RelativeError(x, MustCompute(d, reversed)), 1e-9);

    const double tolerance = shape.pixel ? 0.07 : 0.02;
    for (size_t shift : {size_t{1}, size_t{7}, size_t{33}, c.size() / 2}) {
      std::vector<cv::Point2f> shifted = c;
      std::rotate(shifted.begin(), shifted.begin() + shift, shifted.end());
      EXPECT_LE(RelativeError(x, MustCompute(d, shifted)), tolerance) << "shift " << shift;
    }
    std::vector<cv::Point2f> backwards(c.rbegin(), c.rend());
    EXPECT_LE(RelativeError(x, MustCompute(d, backwards)), tolerance);
  }
}

TEST(EigenCssTest, DistinctShapesDiffer) {
  EigenCssDescriptor d({});
  const std::vector<NamedContour> shapes = InvarianceShapes();
  double closest = 1e9;
  for (size_t i = 0; i < shapes.size(); ++i) {
    for (size_t j = 0; j < shapes.size(); ++j) {
      if (i == j) continue;
      closest = std::min(closest, RelativeError(MustCompute(d, shapes[i].points),
                                                MustCompute(d, shapes[j].points)));
    }
  }
  EXPECT_GT(closest, 0.12);  // measured 0.146 (kimia classes), twice the shift tolerance
}

// The explicit reference for the marginal-sum shortcut: the CSS image padded by the
// kernel radius (wrapped along u, zeros along sigma), blurred in 2-D by OpenCV with the
// same kernel (sampled Gaussian sigma 5, radius ceil(4 sigma)), cropped, summed; r~ by a
// direct O(n^2) DFT.
FeatureVector ExplicitFeature(const cv::Mat1f& css, double sigma, int u_border_type) {
  const int radius = static_cast<int>(std::ceil(4 * sigma));
  cv::Mat image;
  css.convertTo(image, CV_64F);
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, 0, 0, radius, radius, u_border_type, cv::Scalar(0));
  cv::copyMakeBorder(padded, padded, radius, radius, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat blurred;
  cv::GaussianBlur(padded, blurred, cv::Size(2 * radius + 1, 2 * radius + 1), sigma, sigma,
                   cv::BORDER_CONSTANT);
  const cv::Mat1d smoothed = blurred(cv::Rect(radius, radius, css.cols, css.rows));
  const int n = css.cols, levels = css.rows;
  std::vector<double> r(n, 0.0);
  FeatureVector x = FeatureVector::Zero(n + levels);
  for (int l = 0; l < levels; ++l) {
    for (int u = 0; u < n; ++u) {
      r[u] += smoothed(l, u);
      x[n + l] += smoothed(l, u);
    }
  }
  std::vector<double> magnitude(n);
  for (int k = 0; k < n; ++k) {
    std::complex<double> sum = 0;
    for (int u = 0; u < n; ++u) sum += r[u] * std::polar(1.0, -2 * std::numbers::pi * k * u / n);
    magnitude[k] = std::abs(sum);
  }
  for (int u = 0; u < n; ++u) {
    std::complex<double> sum = 0;
    for (int k = 0; k < n; ++k) {
      sum += magnitude[k] * std::polar(1.0, 2 * std::numbers::pi * k * u / n);
    }
    x[u] = std::abs(sum) / n;
  }
  return x;
}

TEST(EigenCssTest, MarginalSumShortcutEqualsExplicit2DSmoothing) {
  EigenCssDescriptor d({});
  std::vector<std::vector<cv::Point2f>> contours = {Star(5, 0.3, 400), Star(3, 0.6, 300)};
  for (int cls : {4, 7, 9}) contours.push_back(KimiaContour(cls, 2));
  for (const auto& c : contours) {
    ASSERT_FALSE(c.empty());
    const cv::Mat1f css = *d.CssImage(c);
    const FeatureVector fast = MustCompute(d, c);
    const FeatureVector explicit_x = ExplicitFeature(css, 5.0, cv::BORDER_WRAP);
    EXPECT_LE((fast - explicit_x).norm(), 1e-9 * explicit_x.norm());
    // The comparison can tell: zero padding along u (an open curve) gives another r.
    const FeatureVector open = ExplicitFeature(css, 5.0, cv::BORDER_CONSTANT);
    EXPECT_GT((fast.head(100) - open.head(100)).norm(), 1e-3 * fast.head(100).norm());
  }
  // Other smoothing widths and image sizes follow the same algebra.
  EigenCssDescriptor::Params p;
  p.samples = 64;
  p.levels = 40;
  p.css_smoothing_sigma = 2.5;
  EigenCssDescriptor small(p);
  const std::vector<cv::Point2f> c = KimiaContour(4, 3);
  const FeatureVector fast = MustCompute(small, c);
  EXPECT_EQ(fast.size(), 104);
  const FeatureVector explicit_x = ExplicitFeature(*small.CssImage(c), 2.5, cv::BORDER_WRAP);
  EXPECT_LE((fast - explicit_x).norm(), 1e-9 * explicit_x.norm());
}

TEST(EigenCssTest, DegenerateContoursAreInvalidArguments) {
  EigenCssDescriptor d({});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<std::vector<cv::Point2f>> bad = {
      {},
      {{1, 1}},
      {{0, 0}, {5, 5}},                     // < 3 points
      {{3, 3}, {3, 3}, {3, 3}, {3, 3}},     // zero length
      {{0, 0}, {1, 1}, {2, 2}},             // collinear
      {{0, 0}, {10, 0}, {20, 0}, {10, 0}},  // a line, out and back
      {{0, 0}, {1, 0}, {nan, 0}, {0, 1}},   // not finite
      {{0, 0}, {1, 0}, {1, inf}, {0, 1}},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    Result<FeatureVector> x = d.Compute(bad[i]);
    ASSERT_FALSE(x.ok()) << "case " << i;
    EXPECT_EQ(x.status().code(), StatusCode::kInvalidArgument) << x.status().ToString();
    EXPECT_FALSE(d.CssImage(bad[i]).ok()) << "case " << i;
  }
  // A one-pixel-wide line traced by OpenCV is the same degenerate out-and-back contour.
  cv::Mat1b line = cv::Mat1b::zeros(10, 40);
  line(cv::Rect(5, 4, 30, 1)) = 255;
  const std::vector<cv::Point2f> traced = testing::LargestContour(line);
  ASSERT_GE(traced.size(), 3u);
  EXPECT_EQ(d.Compute(traced).status().code(), StatusCode::kInvalidArgument);
}

TEST(EigenCssTest, RepeatedPointsChangeNothing) {
  EigenCssDescriptor d({});
  const std::vector<cv::Point2f> c = KimiaContour(2, 1);
  ASSERT_FALSE(c.empty());
  std::vector<cv::Point2f> repeated;
  for (size_t i = 0; i < c.size(); ++i) {
    repeated.push_back(c[i]);
    if (i % 3 == 0) repeated.push_back(c[i]);
    if (i % 10 == 0) repeated.push_back(c[i]);
  }
  repeated.push_back(c[0]);  // closing point repeated too
  EXPECT_LE(RelativeError(MustCompute(d, c), MustCompute(d, repeated)), 1e-12);
  // A tiny triangle is valid, and gives a finite (convex: zero) feature.
  const FeatureVector tri = MustCompute(d, {{0, 0}, {1e-3f, 0}, {0, 1e-3f}});
  EXPECT_TRUE(tri.allFinite());
}

TEST(EigenCssTest, NeverNaNOnRandomContours) {
  EigenCssDescriptor d({});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> coord(-50, 50);
  std::uniform_int_distribution<int> count(3, 60);
  int computed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<cv::Point2f> c(count(rng));
    for (cv::Point2f& p : c) p = {coord(rng), coord(rng)};
    if (trial % 3 == 1) c = testing::Rasterised(c, 1.0);  // pixel contour of the polygon
    if (trial % 3 == 2) {  // quantised to few values: many repeated and collinear points
      for (cv::Point2f& p : c) p = {std::round(p.x / 40), std::round(p.y / 40)};
    }
    Result<FeatureVector> x = d.Compute(c);
    if (!x.ok()) {
      EXPECT_EQ(x.status().code(), StatusCode::kInvalidArgument) << x.status().ToString();
      continue;
    }
    ++computed;
    ASSERT_TRUE(x->allFinite()) << "trial " << trial;
  }
  EXPECT_GT(computed, 200);
}

TEST(EigenCssTest, InvalidParamsAreReported) {
  for (auto bad : std::vector<EigenCssDescriptor::Params>{{.samples = 2},
                                                          {.levels = 0},
                                                          {.sigma_first = 0},
                                                          {.sigma_step = -1},
                                                          {.css_smoothing_sigma = std::nan("")}}) {
    EXPECT_EQ(bad.Validate().code(), StatusCode::kInvalidArgument);
    EigenCssDescriptor d(bad);
    EXPECT_EQ(d.Compute(Star(5, 0.3, 100)).status().code(), StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(EigenCssDescriptor::Params{}.Validate().ok());
}

TEST(EigenCssTest, ComputeIsThreadSafeAndCopiesShareThePlans) {
  std::vector<std::vector<cv::Point2f>> contours;
  for (int cls = 1; cls <= 9; ++cls) contours.push_back(KimiaContour(cls, 4));
  std::vector<FeatureVector> serial;
  auto original = std::make_unique<EigenCssDescriptor>(EigenCssDescriptor::Params{});
  for (const auto& c : contours) serial.push_back(MustCompute(*original, c));

  const EigenCssDescriptor copy = *original;
  original.reset();  // the copy keeps the shared tables alive
  std::vector<std::vector<FeatureVector>> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep) {
        for (const auto& c : contours) results[t].push_back(*copy.Compute(c));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const auto& r : results) {
    ASSERT_EQ(r.size(), contours.size() * 20);
    for (size_t i = 0; i < r.size(); ++i) EXPECT_EQ(r[i], serial[i % contours.size()]);
  }
}

TEST(ResampleClosedContourTest, EqualArcLengthStepsFromTheFirstPoint) {
  // Square of side 10, perimeter 40: 8 samples every 5 units, from (0, 0).
  const std::vector<cv::Point2f> square = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  Result<std::vector<cv::Point2d>> r = ResampleClosedContour(square, 8);
  ASSERT_TRUE(r.ok());
  const std::vector<cv::Point2d> expected = {{0, 0},   {5, 0},  {10, 0}, {10, 5},
                                             {10, 10}, {5, 10}, {0, 10}, {0, 5}};
  ASSERT_EQ(r->size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR((*r)[i].x, expected[i].x, 1e-12) << i;
    EXPECT_NEAR((*r)[i].y, expected[i].y, 1e-12) << i;
  }
  // Repeated points (zero-length segments) are skipped.
  Result<std::vector<cv::Point2d>> rr =
      ResampleClosedContour({{0, 0}, {0, 0}, {10, 0}, {10, 10}, {10, 10}, {0, 10}, {0, 0}}, 8);
  ASSERT_TRUE(rr.ok());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR((*rr)[i].x, expected[i].x, 1e-12) << i;
    EXPECT_NEAR((*rr)[i].y, expected[i].y, 1e-12) << i;
  }
  EXPECT_FALSE(ResampleClosedContour(square, 0).ok());
  EXPECT_FALSE(ResampleClosedContour({{0, 0}, {1, 1}}, 8).ok());
  EXPECT_FALSE(ResampleClosedContour({{2, 2}, {2, 2}, {2, 2}}, 8).ok());
}

}  // namespace
}  // namespace silhouette
