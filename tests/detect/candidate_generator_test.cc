#include "silhouette/detect/candidate_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "silhouette/contours/contour_extractor.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

// A view whose pixel (r, c) shows scan point r * width + c, a wall of points 1 cm apart
// at depth `depth(r, c)`; the contours are those of the painted rectangles.
struct PlanarView {
  Scan scan;
  ViewSegmentation view;
};

struct Patch {
  cv::Rect pixels;
  double depth_m;
};

PlanarView MakeView(const std::vector<Patch>& patches, cv::Size size = {80, 60}) {
  PlanarView out;
  Scan& scan = out.scan;
  scan.width = size.width;
  scan.height = size.height;
  scan.points.assign(static_cast<size_t>(scan.size()), Eigen::Vector3f::Constant(NAN));
  scan.valid.assign(static_cast<size_t>(scan.size()), 0);
  RangeImage& image = out.view.image;
  image.point_index = cv::Mat1i(size, -1);
  image.range_m = cv::Mat1f(size, 0.f);
  image.gray = cv::Mat1b(size, 0);
  cv::Mat1b binary(size, 0);
  for (const Patch& patch : patches) {
    for (int r = patch.pixels.y; r < patch.pixels.br().y; ++r) {
      for (int c = patch.pixels.x; c < patch.pixels.br().x; ++c) {
        const int index = scan.Index(r, c);
        scan.points[index] = Eigen::Vector3f(static_cast<float>(patch.depth_m), -0.01f * c,
                                             0.01f * (size.height - r));
        scan.valid[index] = 1;
        image.point_index(r, c) = index;
        image.range_m(r, c) = static_cast<float>(patch.depth_m);
        binary(r, c) = 255;
      }
    }
  }
  ContourExtractor::Params p;
  p.min_area_px = 4;
  p.min_points = 4;
  out.view.binary = binary;
  out.view.contours = *ContourExtractor(p).Extract(binary);
  return out;
}

std::vector<std::vector<int>> UnionParts(const ViewCandidates& c) {
  std::vector<std::vector<int>> out;
  for (const Candidate& k : c.candidates) {
    if (k.parts.size() > 1) out.push_back(k.parts);
  }
  return out;
}

TEST(CandidateGeneratorTest, SinglesFirstThenTheUnionOfNeighboursAtOneDepth) {
  // Two parts 2 px apart at the same depth: a body and an arm split by the binariser.
  const PlanarView v = MakeView({{{10, 10, 20, 30}, 3.0}, {{32, 15, 8, 20}, 3.0}});
  ASSERT_EQ(v.view.contours.size(), 2u);
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->candidates.size(), 3u);
  EXPECT_EQ(c->candidates[0].parts, std::vector<int>{0});
  EXPECT_EQ(c->candidates[1].parts, std::vector<int>{1});
  const Candidate& u = c->candidates[2];
  EXPECT_EQ(u.parts, (std::vector<int>{0, 1}));
  // The outline goes around both parts and the gap between them.
  EXPECT_EQ(u.contour.bbox, cv::Rect(10, 10, 30, 30));
  EXPECT_GT(u.contour.area_px, v.view.contours[0].area_px + v.view.contours[1].area_px);
}

TEST(CandidateGeneratorTest, NoUnionAcrossADepthStep) {
  // The same layout, the second part 1 m behind: a person in front of a cupboard.
  const PlanarView v = MakeView({{{10, 10, 20, 30}, 3.0}, {{32, 15, 8, 20}, 4.0}});
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(UnionParts(*c).empty());
  // ... unless the gap allowed is larger than the step.
  CandidateGenerator::Params wide;
  wide.max_gap_m = 1.2;
  c = CandidateGenerator(wide).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(UnionParts(*c).size(), 1u);
}

TEST(CandidateGeneratorTest, NoUnionOfRegionsFarApartInTheImage) {
  const PlanarView v = MakeView({{{10, 10, 20, 30}, 3.0}, {{40, 15, 8, 20}, 3.0}});
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(UnionParts(*c).empty());
}

TEST(CandidateGeneratorTest, ConnectedSetsOfAChainUpToMaxParts) {
  // a - b - c in a row: {a,b}, {b,c}, {a,b,c}; never {a,c}, which do not touch.
  const PlanarView v =
      MakeView({{{5, 10, 20, 30}, 3.0}, {{27, 10, 20, 30}, 3.0}, {{49, 10, 20, 30}, 3.0}});
  ASSERT_EQ(v.view.contours.size(), 3u);
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  std::vector<std::vector<int>> unions = UnionParts(*c);
  std::sort(unions.begin(), unions.end());
  ASSERT_EQ(unions.size(), 3u);
  for (const auto& parts : unions) {
    EXPECT_FALSE(parts.size() == 2 && parts.front() != parts.back() - 1)
        << "a union of two parts that do not touch";
  }
  EXPECT_EQ(std::count_if(unions.begin(), unions.end(), [](auto& p) { return p.size() == 3; }), 1);

  CandidateGenerator::Params pairs;
  pairs.max_parts = 2;
  c = CandidateGenerator(pairs).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(UnionParts(*c).size(), 2u);

  CandidateGenerator::Params one;
  one.max_unions = 1;
  c = CandidateGenerator(one).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(UnionParts(*c).size(), 1u);

  CandidateGenerator::Params off;
  off.unions = false;
  c = CandidateGenerator(off).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->candidates.size(), 3u);
}

TEST(CandidateGeneratorTest, UnionsLargerThanAnObjectAreLeftOut) {
  // Three parts 0.64 m wide together (1 cm per pixel); 0.5 m allowed.
  const PlanarView v =
      MakeView({{{5, 10, 20, 30}, 3.0}, {{27, 10, 20, 30}, 3.0}, {{49, 10, 20, 30}, 3.0}});
  CandidateGenerator::Params small;
  small.max_union_size_m = 0.5;
  Result<ViewCandidates> c = CandidateGenerator(small).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  for (const auto& parts : UnionParts(*c)) EXPECT_EQ(parts.size(), 2u);
}

TEST(CandidateGeneratorTest, PointsOfTheUnionAreThoseOfItsParts) {
  const PlanarView v = MakeView({{{10, 10, 20, 30}, 3.0}, {{32, 15, 8, 20}, 3.0}});
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(v.scan, v.view);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->candidates.size(), 3u);
  const PointsSummary whole =
      SummarisePartPoints(v.scan, v.view.image, c->region_of_pixel, c->candidates[2]);
  EXPECT_EQ(whole.num_points, 20 * 30 + 8 * 20);  // the gap has no point
  EXPECT_NEAR(whole.extent_m.y(), 0.29, 1e-5);    // columns 10..39
  EXPECT_NEAR(whole.centroid_m.x(), 3.0, 1e-5);
  const PointsSummary arm =
      SummarisePartPoints(v.scan, v.view.image, c->region_of_pixel, c->candidates[1]);
  EXPECT_EQ(arm.num_points, 8 * 20);
}

// An object the depth split cuts in two, as a person leaning forward is cut at the waist:
// an upper box 0.2 m nearer than the lower one it stands on. The segmenter gives the two
// parts, and the union of both is a candidate.
TEST(CandidateGeneratorTest, RejoinsTheTwoPartsOfAnObjectTheDepthSplitCut) {
  testing::FixtureScene scene = testing::WallFloorBoxScene();
  scene.boxes[0] = {Eigen::Vector3d(3.0, -0.3, -1.0), Eigen::Vector3d(3.4, 0.3, -0.2)};
  scene.boxes.push_back({Eigen::Vector3d(2.8, -0.3, -0.2), Eigen::Vector3d(3.2, 0.3, 0.6)});
  const testing::FixtureScan f = testing::MakeFixtureScan(scene);
  Segmenter::Params split;
  split.split.enabled = true;
  Result<ViewSegmentation> seg =
      Segmenter(split).SegmentView(f.scan, f.labels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  // The contour (by index) that each box's pixels mostly lie in.
  const auto contour_of = [&](int surface) {
    int best = -1, best_count = 0;
    for (size_t i = 0; i < seg->contours.size(); ++i) {
      const cv::Mat1b mask = ContourMask(seg->contours[i], seg->image.gray.size());
      int count = 0;
      for (int r = 0; r < mask.rows; ++r) {
        for (int c = 0; c < mask.cols; ++c) {
          const int index = seg->image.point_index(r, c);
          count += mask(r, c) && index >= 0 && f.surface[index] == surface;
        }
      }
      if (count > best_count) best = static_cast<int>(i), best_count = count;
    }
    return best;
  };
  const int lower = contour_of(2), upper = contour_of(3);
  ASSERT_GE(lower, 0);
  ASSERT_GE(upper, 0);
  ASSERT_NE(lower, upper) << "the split keeps the two boxes apart";
  Result<ViewCandidates> c = CandidateGenerator({}).Generate(f.scan, *seg);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  const std::vector<int> both = {std::min(lower, upper), std::max(lower, upper)};
  int unions = 0;
  for (const Candidate& k : c->candidates) unions += k.parts == both;
  EXPECT_EQ(unions, 1);
}

TEST(CandidateGeneratorTest, BadParamsAreNamed) {
  const PlanarView v = MakeView({{{10, 10, 20, 30}, 3.0}});
  CandidateGenerator::Params p;
  p.max_gap_m = -1;
  Result<ViewCandidates> c = CandidateGenerator(p).Generate(v.scan, v.view);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("max_gap_m"), std::string::npos);
  p = {};
  p.max_parts = 1;
  EXPECT_EQ(CandidateGenerator(p).Generate(v.scan, v.view).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
