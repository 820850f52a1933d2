#include "server/grpc/request_convert.h"

#include <gtest/gtest.h>

#include <cmath>

namespace silhouette {
namespace {

// A 4 x 3 organized scan, all points valid: x 3, y 0.1 c, z 0.1 r for row r as the
// wire has it (`upside_down`: z 0.1 (2 - r), the top row first, which the conversion
// turns the right way up).
v1::AddExamplesRequest OneScan(bool upside_down = false) {
  Scan scan;
  scan.width = 4;
  scan.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const float z = 0.1f * static_cast<float>(upside_down ? 2 - r : r);
      scan.points.emplace_back(3.0f, 0.1f * static_cast<float>(c), z);
      scan.valid.push_back(1);
    }
  }
  v1::AddExamplesRequest req;
  req.set_class_name("chair");
  ScanToProto(scan, req.add_examples()->mutable_scan()->mutable_scan());
  return req;
}

// The one example the request converts to.
ServiceCore::Example Converted(const v1::AddExamplesRequest& req) {
  Result<std::vector<ServiceCore::Example>> ex = ExamplesFromProto(req, {});
  EXPECT_TRUE(ex.ok()) << ex.status().ToString();
  EXPECT_EQ(ex.ok() ? ex->size() : 0u, 1u);
  return ex.ok() && ex->size() == 1 ? ex->front() : ServiceCore::Example{};
}

Status Refusal(const v1::AddExamplesRequest& req) { return ExamplesFromProto(req, {}).status(); }

TEST(RequestConvertTest, EachMarkingIsCopiedAsSentForTheCore) {
  v1::AddExamplesRequest req = OneScan();
  v1::ScanExample* scan = req.mutable_examples(0)->mutable_scan();
  v1::Box3* box = scan->mutable_box();
  box->mutable_min()->set_x(2.9);
  box->mutable_min()->set_y(0.05);
  box->mutable_min()->set_z(-0.05);
  box->mutable_max()->set_x(3.1);
  box->mutable_max()->set_y(0.25);
  box->mutable_max()->set_z(0.15);
  ServiceCore::Example e = Converted(req);
  EXPECT_FALSE(e.is_silhouette);
  EXPECT_EQ(e.scan.size(), 12);
  ASSERT_TRUE(std::holds_alternative<MarkedBox>(e.marking));
  EXPECT_EQ(std::get<MarkedBox>(e.marking).min_m, Eigen::Vector3d(2.9, 0.05, -0.05));
  EXPECT_EQ(std::get<MarkedBox>(e.marking).max_m, Eigen::Vector3d(3.1, 0.25, 0.15));
  // An inverted box is the core's to refuse (example_marking_test.cc).
  box->mutable_min()->set_x(3.2);
  EXPECT_TRUE(std::holds_alternative<MarkedBox>(Converted(req).marking));

  for (int64_t i : {3, 12}) scan->mutable_indices()->add_indices(i);
  e = Converted(req);
  ASSERT_TRUE(std::holds_alternative<MarkedIndices>(e.marking));
  EXPECT_EQ(std::get<MarkedIndices>(e.marking).indices, (std::vector<int64_t>{3, 12}));
  EXPECT_TRUE(e.cell_of_point.empty());  // the wire's order is the scan's

  auto* lists = scan->mutable_instances();
  lists->add_instances()->add_indices(0);
  lists->add_instances()->add_indices(1);
  lists->mutable_instances(1)->add_indices(11);
  e = Converted(req);
  ASSERT_TRUE(std::holds_alternative<MarkedInstances>(e.marking));
  EXPECT_EQ(std::get<MarkedInstances>(e.marking).instances,
            (std::vector<std::vector<int64_t>>{{0}, {1, 11}}));

  for (uint32_t label : {0u, 1u, 256u}) scan->mutable_labels()->add_labels(label);
  e = Converted(req);
  ASSERT_TRUE(std::holds_alternative<MarkedLabels>(e.marking));
  EXPECT_EQ(std::get<MarkedLabels>(e.marking).labels, (std::vector<uint32_t>{0, 1, 256}));

  cv::Mat1b mask = cv::Mat1b::zeros(6, 8);
  mask(2, 3) = 255;
  GrayImageToProto(mask, scan->mutable_mask());
  e = Converted(req);
  ASSERT_TRUE(std::holds_alternative<MarkedMask>(e.marking));
  EXPECT_EQ(std::get<MarkedMask>(e.marking).mask.size(), cv::Size(8, 6));
  EXPECT_EQ(std::get<MarkedMask>(e.marking).mask(2, 3), 255);

  // Unmarked: the core refuses it, naming the example (example_marking_test.cc).
  e = Converted(OneScan());
  EXPECT_TRUE(std::holds_alternative<std::monostate>(e.marking));
}

TEST(RequestConvertTest, IndicesNumberThePointsAsSent) {
  // Sent top row first: the scan's rows are reversed, so wire point 0 is cell 8.
  v1::AddExamplesRequest req = OneScan(/*upside_down=*/true);
  for (int64_t i : {0, 5})
    req.mutable_examples(0)->mutable_scan()->mutable_indices()->add_indices(i);
  const ServiceCore::Example e = Converted(req);
  ASSERT_EQ(e.cell_of_point.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(e.cell_of_point[i], (2 - i / 4) * 4 + i % 4) << i;
  Result<std::vector<uint8_t>> marked =
      MarkCells(e.scan, e.cell_of_point, e.marking, Segmenter({}), "examples[0].scan");
  ASSERT_TRUE(marked.ok()) << marked.status().ToString();
  std::vector<uint8_t> want(12, 0);
  want[8] = want[5] = 1;
  EXPECT_EQ(*marked, want);
  EXPECT_FLOAT_EQ(e.scan.points[8].z(), 0.2f);  // wire point 0, the top row's first
}

TEST(RequestConvertTest, ViewsAreKeptAndWhatCannotBeReadIsRefusedByField) {
  v1::AddExamplesRequest req = OneScan();
  v1::ScanExample* ex = req.mutable_examples(0)->mutable_scan();
  ex->mutable_indices()->add_indices(3);
  PoseToProto(Eigen::Isometry3d(Eigen::Translation3d(0, 0.5, 0)), ex->add_views());
  const ServiceCore::Example e = Converted(req);
  ASSERT_EQ(e.views.size(), 1u);
  EXPECT_DOUBLE_EQ(e.views[0].translation().y(), 0.5);

  ex->add_views()->mutable_orientation()->set_w(2);
  Status s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan.views[1]", 0), 0u) << s.message();

  req = OneScan();
  req.mutable_examples(0)->mutable_scan()->mutable_mask()->set_png("not a png");
  s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[0].scan.mask", 0), 0u) << s.message();
}

TEST(RequestConvertTest, SilhouettesAndExamplesWithoutASource) {
  v1::AddExamplesRequest req;
  req.set_class_name("chair");
  cv::Mat1b image = cv::Mat1b::zeros(20, 30);
  image(cv::Rect(5, 4, 12, 10)) = 255;
  GrayImageToProto(image, req.add_examples()->mutable_silhouette()->mutable_image());
  const ServiceCore::Example e = Converted(req);
  EXPECT_TRUE(e.is_silhouette);
  EXPECT_EQ(cv::countNonZero(e.silhouette), 120);

  // An example with neither source names the example.
  req.add_examples();
  Status s = Refusal(req);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("examples[1]: neither scan nor silhouette", 0), 0u) << s.message();
}

}  // namespace
}  // namespace silhouette
