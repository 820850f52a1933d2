#include "server/request_convert.h"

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

}  // namespace
}  // namespace silhouette
