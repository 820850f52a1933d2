#include "server/grpc/request_convert.h"

#include <gtest/gtest.h>

#include <cmath>

namespace silhouette {
namespace {

// A 4 x 3 organized scan, bottom row first, all points valid, sent as the wire has it.
v1::AddExamplesRequest OneScan() {
  Scan scan;
  scan.width = 4;
  scan.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      scan.points.emplace_back(3.0f, 0.1f * static_cast<float>(c), 0.1f * static_cast<float>(r));
      scan.valid.push_back(1);
    }
  }
  v1::AddExamplesRequest req;
  req.set_class_name("chair");
  ScanToProto(scan, req.add_examples()->mutable_scan()->mutable_scan());
  return req;
}

std::vector<uint8_t> Marked(const v1::AddExamplesRequest& req) {
  const Segmenter segmenter({});
  Result<std::vector<ServiceCore::Example>> ex = ExamplesFromProto(req, {}, segmenter);
  EXPECT_TRUE(ex.ok()) << ex.status().ToString();
  return ex.ok() && ex->size() == 1 ? ex->front().marked : std::vector<uint8_t>{};
}

Status Refusal(const v1::AddExamplesRequest& req) {
  const Segmenter segmenter({});
  return ExamplesFromProto(req, {}, segmenter).status();
}

TEST(RequestConvertTest, InstancesAreNumberedFromOneInTheirOrder) {
  v1::AddExamplesRequest req = OneScan();
  auto* lists = req.mutable_examples(0)->mutable_scan()->mutable_instances();
  for (int64_t i : {0, 1}) lists->add_instances()->add_indices(i);
  lists->mutable_instances(1)->add_indices(11);
  const std::vector<uint8_t> marked = Marked(req);
  ASSERT_EQ(marked.size(), 12u);
  EXPECT_EQ(marked[0], 1);
  EXPECT_EQ(marked[1], 2);
  EXPECT_EQ(marked[11], 2);
  EXPECT_EQ(std::count(marked.begin(), marked.end(), 0), 9);
}

TEST(RequestConvertTest, LabelsGiveOneValuePerPoint) {
  v1::AddExamplesRequest req = OneScan();
  auto* labels = req.mutable_examples(0)->mutable_scan()->mutable_labels();
  for (int i = 0; i < 12; ++i) labels->add_labels(i % 3 == 0 ? 1 + i / 6 : 0);
  const std::vector<uint8_t> marked = Marked(req);
  ASSERT_EQ(marked.size(), 12u);
  EXPECT_EQ(marked[0], 1);
  EXPECT_EQ(marked[3], 1);
  EXPECT_EQ(marked[6], 2);
  EXPECT_EQ(marked[9], 2);
  EXPECT_EQ(marked[1], 0);
}

TEST(RequestConvertTest, BadMarkingsAreRefusedNamingTheField) {
  v1::AddExamplesRequest req = OneScan();
  auto* lists = req.mutable_examples(0)->mutable_scan()->mutable_instances();
  lists->add_instances()->add_indices(5);
  lists->add_instances()->add_indices(5);  // one point in two instances
  Status s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan.instances[1]: point 5 is also in instance 0", 0),
            0u)
      << s.message();

  req = OneScan();
  req.mutable_examples(0)->mutable_scan()->mutable_instances()->add_instances()->add_indices(12);
  s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("instances[0]: index 12 outside"), std::string::npos) << s.message();

  req = OneScan();
  req.mutable_examples(0)->mutable_scan()->mutable_instances();  // set, but empty
  EXPECT_EQ(Refusal(req).code(), StatusCode::kInvalidArgument);

  req = OneScan();
  auto* labels = req.mutable_examples(0)->mutable_scan()->mutable_labels();
  for (int i = 0; i < 11; ++i) labels->add_labels(0);
  s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("labels: 11 labels for a scan of 12 points"), std::string::npos)
      << s.message();
  labels->add_labels(256);
  s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("labels[11]: instance 256 above 255"), std::string::npos)
      << s.message();
}

TEST(RequestConvertTest, ABoxMarksThePointsInsideItAndAViewIsKept) {
  v1::AddExamplesRequest req = OneScan();
  v1::ScanExample* ex = req.mutable_examples(0)->mutable_scan();
  // Points at x 3, y 0.1 c, z 0.1 r: the box takes columns 1-2 of rows 0-1.
  v1::Box3* box = ex->mutable_box();
  box->mutable_min()->set_x(2.9);
  box->mutable_min()->set_y(0.05);
  box->mutable_min()->set_z(-0.05);
  box->mutable_max()->set_x(3.1);
  box->mutable_max()->set_y(0.25);
  box->mutable_max()->set_z(0.15);
  PoseToProto(Eigen::Isometry3d(Eigen::Translation3d(0, 0.5, 0)), ex->add_views());
  const Segmenter segmenter({});
  Result<std::vector<ServiceCore::Example>> got = ExamplesFromProto(req, {}, segmenter);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->size(), 1u);
  const ServiceCore::Example& e = got->front();
  EXPECT_FALSE(e.is_silhouette);
  ASSERT_EQ(e.marked.size(), 12u);
  EXPECT_EQ(std::count(e.marked.begin(), e.marked.end(), 1), 4);
  for (int i : {1, 2, 5, 6}) EXPECT_EQ(e.marked[i], 1) << i;
  ASSERT_EQ(e.views.size(), 1u);
  EXPECT_DOUBLE_EQ(e.views[0].translation().y(), 0.5);

  // An inverted box, and a view that is not a pose, are refused by field. (A box that
  // holds no point marks nothing here; the core refuses an example without a positive.)
  box->mutable_min()->set_x(3.2);
  Status s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan.box: min must be below max", 0), 0u) << s.message();
  req = OneScan();
  req.mutable_examples(0)->mutable_scan()->mutable_indices()->add_indices(3);
  req.mutable_examples(0)->mutable_scan()->add_views()->mutable_orientation()->set_w(2);
  s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan.views[0]", 0), 0u) << s.message();
}

TEST(RequestConvertTest, SilhouettesAndUnmarkedExamples) {
  v1::AddExamplesRequest req;
  req.set_class_name("chair");
  cv::Mat1b image = cv::Mat1b::zeros(20, 30);
  image(cv::Rect(5, 4, 12, 10)) = 255;
  GrayImageToProto(image, req.add_examples()->mutable_silhouette()->mutable_image());
  const Segmenter segmenter({});
  Result<std::vector<ServiceCore::Example>> got = ExamplesFromProto(req, {}, segmenter);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->size(), 1u);
  EXPECT_TRUE(got->front().is_silhouette);
  EXPECT_EQ(cv::countNonZero(got->front().silhouette), 120);

  // An example with neither source, and a scan without a marking, name the example.
  req.add_examples();
  Status s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[1]", 0), 0u) << s.message();
  s = Refusal(OneScan());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan", 0), 0u) << s.message();
}

}  // namespace
}  // namespace silhouette
