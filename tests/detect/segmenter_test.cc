#include "silhouette/detect/segmenter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureScan;
using testing::MakeFixtureScan;

constexpr int kWall = 0, kFloor = 1, kBox = 2, kSmallBox = 3;  // WallFloorTwoBoxesScene

// The surface most of a contour's pixels show, and the share of it.
std::pair<int, double> MajoritySurface(const Contour& contour, const RangeImage& image,
                                       const FixtureScan& f) {
  const cv::Mat1b mask = ContourMask(contour, image.gray.size());
  std::map<int, int> votes;
  int total = 0;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (!mask(r, c) || image.point_index(r, c) < 0) continue;
      ++votes[f.surface[image.point_index(r, c)]];
      ++total;
    }
  }
  std::pair<int, int> best{-1, 0};
  for (const auto& [surface, n] : votes) {
    if (n > best.second) best = {surface, n};
  }
  return {best.first, total ? static_cast<double>(best.second) / total : 0.0};
}

// Pixels whose centre ray from the view origin meets `surface` first.
int ProjectedArea(const testing::FixtureScene& scene, const RangeImage& image, int surface) {
  const Eigen::Vector3d origin = image.view_from_scanner.inverse().translation();
  int n = 0;
  for (int r = 0; r < image.gray.rows; ++r) {
    for (int c = 0; c < image.gray.cols; ++c) {
      const double az = image.projection.azimuth_max_rad - (c + 0.5) * image.projection.rad_per_px;
      const double el =
          image.projection.elevation_max_rad - (r + 0.5) * image.projection.rad_per_px;
      const auto hit = testing::CastRay(scene, origin, testing::Direction(az, el));
      n += hit && hit->second == surface;
    }
  }
  return n;
}

TEST(SegmenterTest, FindsEachObjectAsOneContourOfItsProjectedArea) {
  const testing::FixtureScene scene = testing::WallFloorTwoBoxesScene();
  const FixtureScan f = MakeFixtureScan(scene);
  const Segmenter segmenter({});
  for (const Eigen::Isometry3d& view : DefaultTrainingViews()) {
    Result<ViewSegmentation> seg = segmenter.SegmentView(f.scan, f.labels, view);
    ASSERT_TRUE(seg.ok()) << seg.status().ToString();
    std::map<int, std::vector<const Contour*>> by_surface;
    for (const Contour& c : seg->contours) {
      const auto [surface, share] = MajoritySurface(c, seg->image, f);
      EXPECT_GT(share, 0.95) << "a contour mixes surfaces";
      by_surface[surface].push_back(&c);
    }
    EXPECT_EQ(by_surface.count(kFloor), 0u);
    for (const int object : {kBox, kSmallBox}) {
      ASSERT_EQ(by_surface[object].size(), 1u) << "object " << object;
      const int area =
          cv::countNonZero(ContourMask(*by_surface[object][0], seg->image.gray.size()));
      const int expected = ProjectedArea(scene, seg->image, object);
      ASSERT_GT(expected, 500);
      EXPECT_NEAR(area, expected, 0.15 * expected) << "object " << object;
    }
    EXPECT_GE(by_surface[kWall].size(), 1u);
  }
}

TEST(SegmenterTest, LabelsTheFloorAwayBeforeSegmenting) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Segmenter segmenter({});
  Result<LabelGrid> labels = segmenter.Label(f.scan);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  Result<ViewSegmentation> seg =
      segmenter.SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  int floor_pixels = 0, pixels = 0;
  for (int r = 0; r < seg->image.point_index.rows; ++r) {
    for (int c = 0; c < seg->image.point_index.cols; ++c) {
      const int i = seg->image.point_index(r, c);
      if (i < 0) continue;
      ++pixels;
      floor_pixels += f.surface[i] == kFloor;
    }
  }
  EXPECT_LT(floor_pixels, pixels / 100);
  int boxes = 0;
  for (const Contour& c : seg->contours) boxes += MajoritySurface(c, seg->image, f).first == kBox;
  EXPECT_EQ(boxes, 1);
}

TEST(SegmenterTest, RecordsEachStage) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  const Segmenter segmenter({});
  StageTimes times;
  Result<LabelGrid> labels = segmenter.Label(f.scan, &times);
  ASSERT_TRUE(labels.ok());
  ASSERT_TRUE(segmenter.SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity(), &times).ok());
  ASSERT_EQ(times.ms.size(), 5u);
  const char* expected[] = {kStageLabelling, kStageRendering, kStageBinarisation, kStageOpening,
                            kStageContours};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(times.ms[i].first, expected[i]);
    EXPECT_GE(times.ms[i].second, 0.0);
  }
}

TEST(SegmenterTest, RejectsBadInput) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  const Segmenter segmenter({});
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  LabelGrid short_labels(f.labels.begin(), f.labels.begin() + 10);
  Result<ViewSegmentation> seg = segmenter.SegmentView(f.scan, short_labels, id);
  EXPECT_EQ(seg.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(seg.status().message().find("labels"), std::string::npos);
  EXPECT_EQ(segmenter.SegmentView(Scan{}, {}, id).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(segmenter.Label(Scan{}).status().code(), StatusCode::kInvalidArgument);

  // A scan of nothing but floor: nothing is left to draw.
  testing::FixtureScene floor_only;
  floor_only.planes.push_back({-Eigen::Vector3d::UnitZ(), 1.0, PointLabel::kFloor});
  testing::FixtureGrid down;
  down.elevation_first_deg = -60;
  down.elevation_last_deg = -10;
  const FixtureScan floor = MakeFixtureScan(floor_only, down);
  Result<LabelGrid> labels = segmenter.Label(floor.scan);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  EXPECT_EQ(segmenter.SegmentView(floor.scan, *labels, id).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(segmenter.SegmentView(floor.scan, floor.labels, id).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST(SegmenterTest, ValidateNamesTheStageAndField) {
  const auto message = [](auto mutate) {
    Segmenter::Params p;
    mutate(p);
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  using P = Segmenter::Params;
  EXPECT_EQ(message([](P& p) { p.render.max_jump_m = -1; }).rfind("render.max_jump_m", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.binarise.block_size_px = 4; }).rfind("binarise.block_size_px", 0),
            0u);
  EXPECT_EQ(message([](P& p) { p.contours.min_points = 0; }).rfind("contours.min_points", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.floor.tau = Degrees(-5); }).rfind("floor.", 0), 0u);
  EXPECT_TRUE(P{}.Validate().ok());
  // The calls check too, without rendering first.
  Segmenter::Params bad;
  bad.contours.min_area_px = -3;
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  Result<ViewSegmentation> seg =
      Segmenter(bad).SegmentView(f.scan, f.labels, Eigen::Isometry3d::Identity());
  EXPECT_EQ(seg.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(seg.status().message().rfind("contours.min_area_px", 0), 0u);
}

TEST(SegmenterTest, DefaultTrainingViewsAreTheScannerAndTwoDisplacedCameras) {
  const std::vector<Eigen::Isometry3d> views = DefaultTrainingViews();
  ASSERT_EQ(views.size(), 3u);
  EXPECT_TRUE(views[0].isApprox(Eigen::Isometry3d::Identity()));
  for (int i = 1; i < 3; ++i) {
    EXPECT_TRUE(views[i].linear().isApprox(Eigen::Matrix3d::Identity()));  // looking forward
    const Eigen::Vector3d camera = views[i].inverse().translation();
    EXPECT_DOUBLE_EQ(camera.x(), 0.0);
    EXPECT_DOUBLE_EQ(std::fabs(camera.y()), 0.5);
    EXPECT_DOUBLE_EQ(std::fabs(camera.z()), 0.2);
  }
  // To opposite sides.
  EXPECT_LT(views[1].translation().y() * views[2].translation().y(), 0);
  EXPECT_LT(views[1].translation().z() * views[2].translation().z(), 0);
}

}  // namespace
}  // namespace silhouette
