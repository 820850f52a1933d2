#include "server/core/example_marking.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "silhouette/detect/example_labeller.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

constexpr int kBox = 2;  // surfaces of WallFloorBoxScene: wall, floor, box

// A 4 x 3 organized scan, bottom row first, every point valid: x 3, y 0.1 c, z 0.1 r.
Scan SmallScan() {
  Scan scan;
  scan.width = 4;
  scan.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      scan.points.emplace_back(3.0f, 0.1f * static_cast<float>(c), 0.1f * static_cast<float>(r));
      scan.valid.push_back(1);
    }
  }
  return scan;
}

const Segmenter& TheSegmenter() {
  static const Segmenter segmenter({});
  return segmenter;
}

Result<std::vector<uint8_t>> Mark(const Marking& marking,
                                  const std::vector<int>& cell_of_point = {}) {
  return MarkCells(SmallScan(), cell_of_point, marking, TheSegmenter(), "examples[2].scan");
}

// The refusal's message, which must start with `field`.
void ExpectRefused(const Result<std::vector<uint8_t>>& got, const std::string& message_start) {
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(got.status().message().rfind(message_start, 0), 0u) << got.status().message();
}

TEST(ExampleMarkingTest, ABoxMarksThePointsInsideIt) {
  // Columns 1-2 of rows 0-1.
  Result<std::vector<uint8_t>> marked = Mark(MarkedBox{{2.9, 0.05, -0.05}, {3.1, 0.25, 0.15}});
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  ASSERT_EQ(marked->size(), 12u);
  EXPECT_EQ(std::count(marked->begin(), marked->end(), 1), 4);
  for (int i : {1, 2, 5, 6}) EXPECT_EQ((*marked)[i], 1) << i;
  // A box that holds no point marks nothing (AddExamples refuses the example later).
  marked = Mark(MarkedBox{{5, 5, 5}, {6, 6, 6}});
  ASSERT_TRUE(marked.ok());
  EXPECT_EQ(std::count(marked->begin(), marked->end(), 0), 12);
}

TEST(ExampleMarkingTest, AnInvertedOrNanBoxIsRefused) {
  const std::string field = "examples[2].scan.box: min must be below max on every axis";
  ExpectRefused(Mark(MarkedBox{{3.2, 0.05, -0.05}, {3.1, 0.25, 0.15}}), field);
  ExpectRefused(Mark(MarkedBox{{2.9, 0.05, 0.15}, {3.1, 0.25, 0.15}}), field);  // flat
  ExpectRefused(Mark(MarkedBox{{2.9, std::nan(""), -0.05}, {3.1, 0.25, 0.15}}), field);
}

TEST(ExampleMarkingTest, IndicesMarkOneObjectInTheClientsPointOrder) {
  Result<std::vector<uint8_t>> marked = Mark(MarkedIndices{{0, 5, 11}});
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  std::vector<uint8_t> want(12, 0);
  want[0] = want[5] = want[11] = 1;
  EXPECT_EQ(*marked, want);

  // The client's points in another order (rows reversed on the way in), one without a
  // cell: each index marks its point's cell, the cell-less one nothing.
  std::vector<int> cell_of_point(13);
  for (int i = 0; i < 12; ++i) cell_of_point[i] = (2 - i / 4) * 4 + i % 4;
  cell_of_point[12] = -1;
  marked = Mark(MarkedIndices{{0, 5, 12}}, cell_of_point);
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  want.assign(12, 0);
  want[8] = want[5] = 1;
  EXPECT_EQ(*marked, want);
}

TEST(ExampleMarkingTest, BadIndicesAreRefusedNamingTheField) {
  ExpectRefused(Mark(MarkedIndices{}), "examples[2].scan.indices: no point index");
  ExpectRefused(Mark(MarkedIndices{{3, 12}}),
                "examples[2].scan.indices: index 12 outside the scan's 12 points");
  ExpectRefused(Mark(MarkedIndices{{-1}}), "examples[2].scan.indices: index -1 outside");
  // The bound is the client's point count, not the scan's cells.
  ExpectRefused(Mark(MarkedIndices{{5}}, {0, 1, 2}),
                "examples[2].scan.indices: index 5 outside the scan's 3 points");
  // A numbering that names no cell of the scan is the caller's error, not a crash.
  ExpectRefused(Mark(MarkedIndices{{0}}, {12}), "examples[2].scan: point 0 has cell 12");
}

TEST(ExampleMarkingTest, InstancesAreNumberedFromOneInTheirOrder) {
  Result<std::vector<uint8_t>> marked = Mark(MarkedInstances{{{0}, {1, 11}}});
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  ASSERT_EQ(marked->size(), 12u);
  EXPECT_EQ((*marked)[0], 1);
  EXPECT_EQ((*marked)[1], 2);
  EXPECT_EQ((*marked)[11], 2);
  EXPECT_EQ(std::count(marked->begin(), marked->end(), 0), 9);
}

TEST(ExampleMarkingTest, BadInstancesAreRefusedNamingTheList) {
  ExpectRefused(Mark(MarkedInstances{}), "examples[2].scan.instances: no instance given");
  ExpectRefused(Mark(MarkedInstances{{{5}, {5}}}),
                "examples[2].scan.instances[1]: point 5 is also in instance 0");
  ExpectRefused(Mark(MarkedInstances{{{12}}}),
                "examples[2].scan.instances[0]: index 12 outside the scan's 12 points");
  ExpectRefused(Mark(MarkedInstances{{{1}, {}}}), "examples[2].scan.instances[1]: no point index");
  MarkedInstances too_many;
  too_many.instances.assign(256, {0});
  ExpectRefused(Mark(too_many), "examples[2].scan.instances: 256 instances, at most 255");
}

TEST(ExampleMarkingTest, LabelsGiveOneValuePerPoint) {
  MarkedLabels labels;
  for (int i = 0; i < 12; ++i) labels.labels.push_back(i % 3 == 0 ? 1 + i / 6 : 0);
  Result<std::vector<uint8_t>> marked = Mark(labels);
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  ASSERT_EQ(marked->size(), 12u);
  EXPECT_EQ((*marked)[0], 1);
  EXPECT_EQ((*marked)[3], 1);
  EXPECT_EQ((*marked)[6], 2);
  EXPECT_EQ((*marked)[9], 2);
  EXPECT_EQ((*marked)[1], 0);
}

TEST(ExampleMarkingTest, BadLabelsAreRefusedNamingTheField) {
  MarkedLabels labels;
  labels.labels.assign(11, 0);
  ExpectRefused(Mark(labels),
                "examples[2].scan.labels: 11 labels for a scan of 12 points (one per point)");
  labels.labels.push_back(256);
  ExpectRefused(Mark(labels), "examples[2].scan.labels[11]: instance 256 above 255");
}

TEST(ExampleMarkingTest, AMaskOverTheScannersRangeImageMarksThePointsItShows) {
  const testing::FixtureScan f = testing::MakeFixtureScan(testing::WallFloorBoxScene());
  Result<LabelGrid> labels = TheSegmenter().Label(f.scan);
  ASSERT_TRUE(labels.ok());
  Result<ViewSegmentation> view =
      TheSegmenter().SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(view.ok());
  // The box's pixels, as a client would paint them over the image the segmenter draws.
  const cv::Mat1i& point_index = view->image.point_index;
  cv::Mat1b mask = cv::Mat1b::zeros(point_index.size());
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      const int i = point_index(r, c);
      if (i >= 0 && f.surface[i] == kBox) mask(r, c) = 255;
    }
  }
  ASSERT_GT(cv::countNonZero(mask), 0);
  Result<std::vector<uint8_t>> marked =
      MarkCells(f.scan, {}, MarkedMask{mask}, TheSegmenter(), "examples[0].scan");
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  // The library's marking under the segmenter's own image (its quality:
  // tests/detect/example_labeller_test.cc), which holds the box's points.
  Result<std::vector<uint8_t>> library = MarkPointsUnderMask(f.scan, mask, TheSegmenter());
  ASSERT_TRUE(library.ok());
  EXPECT_EQ(*marked, *library);
  int box_points_marked = 0;
  for (int i = 0; i < f.scan.size(); ++i) box_points_marked += (*marked)[i] && f.surface[i] == kBox;
  EXPECT_GT(box_points_marked, 0);

  // A mask of another size is refused, giving the size the image has.
  ExpectRefused(MarkCells(f.scan, {}, MarkedMask{cv::Mat1b::zeros(10, 10)}, TheSegmenter(),
                          "examples[0].scan"),
                "examples[0].scan.mask: mask: expected " + std::to_string(mask.cols) + " x " +
                    std::to_string(mask.rows));
}

TEST(ExampleMarkingTest, AnUnmarkedScanIsRefused) {
  ExpectRefused(Mark(Marking{}),
                "examples[2].scan: one of mask, box, indices, instances or labels must mark "
                "the object");
}

}  // namespace
}  // namespace silhouette
