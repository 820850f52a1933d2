#include "silhouette/detect/example_labeller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureScan;
using testing::MakeFixtureScan;

constexpr int kBox = 2;  // surfaces of WallFloorTwoBoxesScene

// Box 1 (x 3..3.4, y -0.4..0.4, z -1..0.2), a little above the floor plane.
std::vector<uint8_t> MarkBox(const Scan& scan) {
  return MarkPointsInBox(scan, Eigen::Vector3d(2.95, -0.45, -0.99),
                         Eigen::Vector3d(3.45, 0.45, 0.25));
}

TEST(ExampleLabellerTest, OnePositivePerViewForTheMarkedObject) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const ExampleLabeller::Params params;
  ASSERT_EQ(params.views.size(), 3u);
  Result<std::vector<LabelledContour>> examples =
      ExampleLabeller(params).Label(f.scan, MarkBox(f.scan));
  ASSERT_TRUE(examples.ok()) << examples.status().ToString();
  std::map<int, int> positives, negatives;
  for (const LabelledContour& e : *examples) {
    ASSERT_GE(e.view_index, 0);
    ASSERT_LT(e.view_index, 3);
    if (e.positive) {
      ++positives[e.view_index];
      EXPECT_GT(e.marked_fraction, 0.9);
    } else {
      ++negatives[e.view_index];
      EXPECT_LE(e.marked_fraction, params.negative_max_fraction);
    }
  }
  for (int v = 0; v < 3; ++v) {
    EXPECT_EQ(positives[v], 1) << "view " << v;
    // The other box; the wall is labelled wall and not drawn.
    EXPECT_GE(negatives[v], 1) << "view " << v << ": the other box";
  }
}

// Views around the marked box add its positives, one per view, after the training
// views' indices; no negative comes from them; and the training views' labels stay.
TEST(ExampleLabellerTest, ObjectViewsAddPositivesOfTheMarkedObjectOnly) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const std::vector<uint8_t> marked = MarkBox(f.scan);
  ExampleLabeller::Params params;
  ASSERT_TRUE(params.object_views.yaw_deg.empty());  // off by default
  const Result<std::vector<LabelledContour>> plain = ExampleLabeller(params).Label(f.scan, marked);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  params.object_views.yaw_deg = {-20, 20};
  params.object_views.distance_factors = {0.8};
  params.object_views.heights_m = {0.2};
  const Result<std::vector<LabelledContour>> more = ExampleLabeller(params).Label(f.scan, marked);
  ASSERT_TRUE(more.ok()) << more.status().ToString();
  ASSERT_EQ(more->size(), plain->size() + 4);
  std::map<int, int> extra_positives;
  for (size_t i = 0; i < more->size(); ++i) {
    const LabelledContour& e = (*more)[i];
    if (i < plain->size()) {
      EXPECT_EQ(e.view_index, (*plain)[i].view_index);
      EXPECT_EQ(e.positive, (*plain)[i].positive);
      continue;
    }
    EXPECT_TRUE(e.positive);
    EXPECT_EQ(e.instance, 1);
    EXPECT_GT(e.marked_fraction, 0.9);
    ++extra_positives[e.view_index];
  }
  for (int v = 3; v < 7; ++v) EXPECT_EQ(extra_positives[v], 1) << "view " << v;
  params.object_views.yaw_deg = {120};
  EXPECT_EQ(ExampleLabeller(params).Label(f.scan, marked).status().code(),
            StatusCode::kInvalidArgument);
}

// A camera orbiting the centre by yaw keeps its distance to it and sees the centre
// where the scanner saw it (straight ahead along the same bearing, turned by yaw).
TEST(ObjectViewsAroundTest, OrbitsDistancesAndHeights) {
  const Eigen::Vector3d centre(4, 1, 0.2), up = Eigen::Vector3d::UnitZ();
  ExampleLabeller::ObjectViews views;
  views.yaw_deg = {30};
  views.distance_factors = {0.5};
  views.heights_m = {-0.4};
  const std::vector<Eigen::Isometry3d> t = ObjectViewsAround(centre, up, views);
  ASSERT_EQ(t.size(), 3u);
  // Orbit: the centre stays as far from the camera, its bearing in the camera frame is
  // the scanner's.
  const Eigen::Vector3d seen = t[0] * centre;
  EXPECT_NEAR(seen.norm(), centre.norm(), 1e-9);
  EXPECT_NEAR((seen - centre).norm(), 0.0, 1e-9);
  const Eigen::Vector3d camera = t[0].inverse().translation();
  EXPECT_NEAR((camera - centre).norm(), centre.norm(), 1e-9);
  EXPECT_NEAR(camera.z(), 0.0, 1e-9);
  const double turned = std::atan2(-(camera - centre).y(), -(camera - centre).x()) -
                        std::atan2(centre.y(), centre.x());
  EXPECT_NEAR(turned * 180 / std::numbers::pi, 30.0, 1e-9);
  // Half the distance, looking the same way.
  EXPECT_NEAR((t[1] * centre).norm(), 0.5 * centre.norm(), 1e-9);
  EXPECT_TRUE(t[1].linear().isIdentity(1e-12));
  // 0.4 m lower.
  EXPECT_NEAR(t[2].inverse().translation().z(), -0.4, 1e-12);
  EXPECT_TRUE(ObjectViewsAround(Eigen::Vector3d::Zero(), up, views).empty());
}

TEST(ExampleLabellerTest, EveryMarkedInstanceIsAPositiveAndNoneANegative) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  std::vector<uint8_t> marked = MarkBox(f.scan);
  const std::vector<uint8_t> second =
      MarkPointsInBox(f.scan, Eigen::Vector3d(4.45, 1.15, -0.99), Eigen::Vector3d(5.05, 1.85, 0.5));
  int second_points = 0;
  for (size_t i = 0; i < marked.size(); ++i) {
    if (second[i]) marked[i] = 2, ++second_points;
  }
  ASSERT_GT(second_points, 100);
  std::vector<InstanceCoverage> coverage;
  Result<std::vector<LabelledContour>> examples =
      ExampleLabeller({}).Label(f.scan, marked, &coverage);
  ASSERT_TRUE(examples.ok()) << examples.status().ToString();
  std::map<int, int> positives_of;
  for (const LabelledContour& e : *examples) {
    if (e.positive) {
      ++positives_of[e.instance];
      EXPECT_GT(e.marked_fraction, 0.9);
    } else {
      EXPECT_EQ(e.instance, 0);
      EXPECT_LE(e.marked_fraction, ExampleLabeller::Params().negative_max_fraction);
    }
  }
  EXPECT_EQ(positives_of[1], 3);  // one per training view
  EXPECT_EQ(positives_of[2], 3);
  ASSERT_EQ(coverage.size(), 2u);
  EXPECT_EQ(coverage[0].instance, 1);
  EXPECT_EQ(coverage[1].instance, 2);
  for (const InstanceCoverage& c : coverage) {
    EXPECT_EQ(c.positives, 3);
    EXPECT_GT(c.coverage, 0.9);
    EXPECT_GT(c.purity, 0.9);
  }

  // The top of box 1 alone is not an object of its own: the candidate holding it is
  // mostly unmarked box, so there is no positive, and the coverage says why.
  const std::vector<uint8_t> top =
      MarkPointsInBox(f.scan, Eigen::Vector3d(2.95, -0.45, 0.0), Eigen::Vector3d(3.45, 0.45, 0.25));
  examples = ExampleLabeller({}).Label(f.scan, top, &coverage);
  ASSERT_TRUE(examples.ok());
  ASSERT_EQ(coverage.size(), 1u);
  EXPECT_EQ(coverage[0].positives, 0);
  EXPECT_GT(coverage[0].coverage, 0.9);
  EXPECT_LT(coverage[0].purity, 0.5);
}

TEST(ExampleLabellerTest, RejectsBadInput) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  const ExampleLabeller labeller({});
  Result<std::vector<LabelledContour>> r = labeller.Label(f.scan, std::vector<uint8_t>(5, 1));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("marked"), std::string::npos);
  r = labeller.Label(f.scan, std::vector<uint8_t>(f.scan.size(), 0));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("no point"), std::string::npos);

  const auto message = [](auto mutate) {
    ExampleLabeller::Params p;
    mutate(p);
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  using P = ExampleLabeller::Params;
  EXPECT_EQ(message([](P& p) { p.positive_min_fraction = 1.5; }).rfind("positive_min_fraction", 0),
            0u);
  EXPECT_EQ(message([](P& p) { p.negative_max_fraction = 0.6; }).rfind("negative_max_fraction", 0),
            0u);
  EXPECT_EQ(message([](P& p) { p.views.clear(); }).rfind("views", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.views[1].translation().x() = NAN; }).rfind("views[1]", 0), 0u);
  EXPECT_EQ(message([](P& p) {
              p.segment.render.pixels_per_degree = 0;
            }).rfind("segment.render.pixels_per_degree", 0),
            0u);
  P bad;
  bad.positive_min_fraction = 0;
  EXPECT_EQ(ExampleLabeller(bad).Label(f.scan, MarkBox(f.scan)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(MarkTest, PointsInBoxAreTheObjectsPoints) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const std::vector<uint8_t> marked = MarkBox(f.scan);
  ASSERT_EQ(marked.size(), static_cast<size_t>(f.scan.size()));
  int box_points = 0, hits = 0, wrong = 0;
  for (int i = 0; i < f.scan.size(); ++i) {
    box_points += f.surface[i] == kBox;
    hits += marked[i] && f.surface[i] == kBox;
    wrong += marked[i] && f.surface[i] != kBox;
  }
  ASSERT_GT(box_points, 500);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(hits, 0.95 * box_points);
}

TEST(MarkTest, PointIndices) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  Result<std::vector<uint8_t>> marked = MarkPointIndices(f.scan, {0, 17, 17, f.scan.size() - 1});
  ASSERT_TRUE(marked.ok());
  ASSERT_EQ(marked->size(), static_cast<size_t>(f.scan.size()));
  int n = 0;
  for (uint8_t m : *marked) n += m;
  EXPECT_EQ(n, 3);
  EXPECT_TRUE((*marked)[17]);
  for (const int64_t bad : {int64_t{-1}, int64_t{f.scan.size()}}) {
    Result<std::vector<uint8_t>> r = MarkPointIndices(f.scan, {3, bad});
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(r.status().message().rfind("indices[1]", 0), 0u) << r.status().message();
  }
}

TEST(MarkTest, PointsUnderAMaskOfTheScannersImage) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Segmenter segmenter({});
  Result<LabelGrid> labels = segmenter.Label(f.scan);
  ASSERT_TRUE(labels.ok());
  Result<ViewSegmentation> seg =
      segmenter.SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(seg.ok());
  // The mask of the box's contour, as a client would paint it over the image.
  const Contour* box = nullptr;
  for (const Contour& c : seg->contours) {
    const cv::Rect b = c.bbox;
    const int i = seg->image.point_index(b.y + b.height / 2, b.x + b.width / 2);
    if (i >= 0 && f.surface[i] == kBox) box = &c;
  }
  ASSERT_NE(box, nullptr);
  const cv::Mat1b mask = ContourMask(*box, seg->image.gray.size());
  Result<std::vector<uint8_t>> marked = MarkPointsUnderMask(f.scan, mask, segmenter);
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  int box_points = 0, hits = 0, wrong = 0;
  for (int i = 0; i < f.scan.size(); ++i) {
    box_points += f.surface[i] == kBox;
    hits += (*marked)[i] && f.surface[i] == kBox;
    wrong += (*marked)[i] && f.surface[i] != kBox;
  }
  EXPECT_LT(wrong, hits / 50);
  EXPECT_GT(hits, 0.9 * box_points);

  Result<std::vector<uint8_t>> bad =
      MarkPointsUnderMask(f.scan, cv::Mat1b::zeros(10, 10), segmenter);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  const std::string expected = std::to_string(mask.cols) + " x " + std::to_string(mask.rows);
  EXPECT_NE(bad.status().message().find(expected), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace silhouette
