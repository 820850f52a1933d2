#include "silhouette/detect/segmenter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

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
  for (const bool split : {false, true}) {
    Segmenter::Params p;
    p.split.enabled = split;
    const Segmenter segmenter(p);
    StageTimes times;
    Result<LabelGrid> labels = segmenter.Label(f.scan, &times);
    ASSERT_TRUE(labels.ok());
    ASSERT_TRUE(segmenter.SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity(), &times).ok());
    std::vector<std::string> expected = {kStageLabelling, kStageRendering, kStageBinarisation,
                                         kStageOpening, kStageContours};
    if (split) expected.insert(expected.end() - 1, kStageSplitting);
    ASSERT_EQ(times.ms.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(times.ms[i].first, expected[i]);
      EXPECT_GE(times.ms[i].second, 0.0);
    }
  }
}

// A box standing against a wall 3.3 m ahead, its front 0.2 m before it.
testing::FixtureScene BoxAgainstTheWall() {
  testing::FixtureScene scene = testing::WallFloorBoxScene();
  scene.planes[kWall].offset_m = 3.3;
  scene.boxes[0].min_m.x() = 3.1;
  scene.boxes[0].max_m.x() = 3.3;
  return scene;
}

// The areas of the contours that show the box (> 95 % of their pixels) in the scanner's
// view, segmented with `p` from `labels`; when there is one, it is checked against the
// box's projected area.
std::vector<int> BoxContourAreas(const testing::FixtureScene& scene, const FixtureScan& f,
                                 const Segmenter::Params& p, const LabelGrid& labels) {
  std::vector<int> areas;
  Result<ViewSegmentation> seg =
      Segmenter(p).SegmentView(f.scan, labels, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(seg.ok()) << seg.status().ToString();
  if (!seg.ok()) return areas;
  for (const Contour& c : seg->contours) {
    const auto [surface, share] = MajoritySurface(c, seg->image, f);
    if (surface == kBox && share > 0.95) {
      areas.push_back(cv::countNonZero(ContourMask(c, seg->image.gray.size())));
    }
  }
  if (areas.size() == 1) {
    const int expected = ProjectedArea(scene, seg->image, kBox);
    EXPECT_GT(expected, 500);
    EXPECT_NEAR(areas[0], expected, 0.15 * expected);
  }
  return areas;
}

// The box's front is within the renderer's max_jump_m of the wall and too shallow a step
// for the adaptive threshold, so box and wall are one binarised region (with the
// fixture's labels, which call the wall object); the depth split makes the box a contour
// of its own.
TEST(SegmenterTest, TheDepthSplitSeparatesABoxFromTheWallItTouches) {
  const testing::FixtureScene scene = BoxAgainstTheWall();
  const FixtureScan f = MakeFixtureScan(scene);
  Segmenter::Params p;
  EXPECT_EQ(BoxContourAreas(scene, f, p, f.labels).size(), 0u)
      << "without the split the box merges with the wall";
  p.split.enabled = true;
  EXPECT_EQ(BoxContourAreas(scene, f, p, f.labels).size(), 1u);
}

// The same scene seen by a depth-camera-like grid (0.1 deg cells): its range image is
// drawn at 10 px/deg, over DepthSplitter::Params::enable_from_pixels_per_degree, so the
// split runs without being enabled and the box is a contour of its own; with the
// automatic rule off it merges with the wall as on the coarse grid.
TEST(SegmenterTest, TheDepthSplitRunsOnFinelyDrawnImages) {
  const testing::FixtureScene scene = BoxAgainstTheWall();
  testing::FixtureGrid fine;
  fine.width = 601;
  fine.height = 401;
  const FixtureScan f = MakeFixtureScan(scene, fine);
  Segmenter::Params p;
  ASSERT_FALSE(p.split.enabled);
  EXPECT_GE(RangeImageRenderer(p.render).PixelsPerDegree(f.scan),
            p.split.enable_from_pixels_per_degree);
  EXPECT_EQ(BoxContourAreas(scene, f, p, f.labels).size(), 1u);
  p.split.enable_from_pixels_per_degree = 0;
  EXPECT_EQ(BoxContourAreas(scene, f, p, f.labels).size(), 0u)
      << "without the split the box merges with the wall";
  // The coarse grid (0.5 deg cells, drawn at 4 px/deg) is left to `enabled`.
  const FixtureScan coarse = MakeFixtureScan(scene);
  EXPECT_LT(RangeImageRenderer(Segmenter::Params().render).PixelsPerDegree(coarse.scan),
            Segmenter::Params().split.enable_from_pixels_per_degree);
}

// The same box, labelled by the segmenter itself: the wall's points become wall and are
// removed like the floor's, and the box is a contour of its own without the depth split.
TEST(SegmenterTest, TheWallLabelsSeparateABoxFromTheWallItTouches) {
  const testing::FixtureScene scene = BoxAgainstTheWall();
  const FixtureScan f = MakeFixtureScan(scene);
  for (const bool walls : {false, true}) {
    Segmenter::Params p;
    p.walls.enabled = walls;
    Result<LabelGrid> labels = Segmenter(p).Label(f.scan);
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    EXPECT_EQ(BoxContourAreas(scene, f, p, *labels).size(), walls ? 1u : 0u)
        << (walls ? "with" : "without") << " wall labels";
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
  EXPECT_EQ(message([](P& p) { p.split.min_angle = Degrees(0); }).rfind("split.min_angle", 0), 0u);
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

// The fixture seen by a scanner pitched `pitch_deg` down: every point turned about y.
FixtureScan PitchedFixture(double pitch_deg) {
  testing::FixtureGrid g;
  g.elevation_first_deg = -40;
  FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene(), g);
  const Eigen::Matrix3f scanner_from_level =
      Eigen::AngleAxisf(static_cast<float>(-pitch_deg * std::numbers::pi / 180.0),
                        Eigen::Vector3f::UnitY())
          .toRotationMatrix();
  for (Eigen::Vector3f& p : f.scan.points) p = scanner_from_level * p;
  return f;
}

// Floor recall and precision of `labels` against the fixture's exact labels.
std::pair<double, double> FloorRecallPrecision(const FixtureScan& f, const LabelGrid& labels) {
  int tp = 0, truth = 0, said = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const bool t = f.labels[i] == PointLabel::kFloor, l = labels[i] == PointLabel::kFloor;
    tp += t && l;
    truth += t;
    said += l;
  }
  return {static_cast<double>(tp) / std::max(truth, 1),
          static_cast<double>(tp) / std::max(said, 1)};
}

TEST(SegmenterTest, AScanWithAPoseThePointsBearOutKeepsThePapersLabels) {
  FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  f.scan.pose.position = Eigen::Vector3d(2, 1, 1);
  f.scan.pose.orientation = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 1, 0).normalized());
  Segmenter::Params p;
  Result<LabelGrid> labels = Segmenter(p).Label(f.scan);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  const LabelGrid paper = *FloorLabeller(p.floor).Label(f.scan);
  // The wall labels follow the floor's, on its object points only.
  int walls = 0;
  for (size_t i = 0; i < paper.size(); ++i) {
    if ((*labels)[i] == PointLabel::kWall) {
      ++walls;
      EXPECT_EQ(paper[i], PointLabel::kObject);
    } else {
      EXPECT_EQ((*labels)[i], paper[i]);
    }
  }
  EXPECT_GT(walls, 0);
  p.walls.enabled = false;
  EXPECT_EQ(*Segmenter(p).Label(f.scan), paper);
}

TEST(SegmenterTest, AScanWithoutPoseOrWithAPoseThePointsContradictIsLevelledByItsSupport) {
  FixtureScan f = PitchedFixture(30);
  ASSERT_TRUE(HasNoPose(f.scan));
  Segmenter::Params off;
  off.level_by_support_plane = false;
  Result<LabelGrid> levelled = Segmenter({}).Label(f.scan);
  Result<LabelGrid> raw = Segmenter(off).Label(f.scan);
  ASSERT_TRUE(levelled.ok() && raw.ok());
  const auto [recall, precision] = FloorRecallPrecision(f, *levelled);
  const auto [raw_recall, raw_precision] = FloorRecallPrecision(f, *raw);
  std::printf("pitched 30 deg, no pose: floor recall %.4f precision %.4f (unlevelled %.4f %.4f)\n",
              recall, precision, raw_recall, raw_precision);
  EXPECT_GT(recall, 0.98);
  EXPECT_GT(precision, 0.98);
  EXPECT_LT(raw_recall, 0.5);
  // A pose turning the scan upside down (as some PCD VIEWPOINTs do) is not borne out by
  // the floor: the same labels as without a pose.
  f.scan.pose.orientation = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX());
  Result<LabelGrid> flipped = Segmenter({}).Label(f.scan);
  ASSERT_TRUE(flipped.ok());
  EXPECT_EQ(*flipped, *levelled);
  // Unless poses are always trusted.
  Segmenter::Params trusting;
  trusting.pose_check_tilt = Degrees(0);
  EXPECT_EQ(*Segmenter(trusting).Label(f.scan), *FloorLabeller(trusting.floor).Label(f.scan));
}

TEST(SegmenterTest, ObjectsKeepTheirShapeAtTheSensorsResolution) {
  // A 0.1 deg grid (a depth camera's): rendered at 10 px/deg by default, at 4 when fixed.
  testing::FixtureGrid g;
  g.width = 601;
  g.height = 401;
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene(), g);
  Segmenter::Params fixed;
  fixed.render.resolution_from_sensor = false;
  std::map<int, cv::Rect> boxes[2];
  std::map<int, double> areas[2];
  double ppd[2];
  int k = 0;
  for (const Segmenter::Params& p : {Segmenter::Params{}, fixed}) {
    Result<ViewSegmentation> seg =
        Segmenter(p).SegmentView(f.scan, f.labels, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(seg.ok()) << seg.status().ToString();
    ppd[k] = std::numbers::pi / 180.0 / seg->image.projection.rad_per_px;
    for (const Contour& c : seg->contours) {
      const int surface = MajoritySurface(c, seg->image, f).first;
      if (surface != kBox && surface != kSmallBox) continue;
      EXPECT_EQ(boxes[k].count(surface), 0u) << "object " << surface << " split at " << ppd[k];
      boxes[k][surface] = c.bbox;
      areas[k][surface] = c.area_px;
    }
    ++k;
  }
  EXPECT_NEAR(ppd[0], 10.0, 0.2);
  EXPECT_DOUBLE_EQ(ppd[1], 4.0);
  const double scale = ppd[0] / ppd[1];
  for (const int object : {kBox, kSmallBox}) {
    ASSERT_EQ(boxes[0].count(object), 1u) << object;
    ASSERT_EQ(boxes[1].count(object), 1u) << object;
    EXPECT_NEAR(areas[0][object] / areas[1][object], scale * scale, 0.1 * scale * scale);
    EXPECT_NEAR(boxes[0][object].width / scale, boxes[1][object].width, 2.0);
    EXPECT_NEAR(boxes[0][object].height / scale, boxes[1][object].height, 2.0);
  }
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
