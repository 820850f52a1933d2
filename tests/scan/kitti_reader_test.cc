#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::AppendRaw;
using testing_util::ReadBytes;
using testing_util::RowsRise;
using testing_util::TempDir;
using testing_util::WriteBytes;

std::string KittiBytes(const std::vector<Eigen::Vector3f>& pts) {
  std::string data;
  for (const Eigen::Vector3f& p : pts) {
    AppendRaw<float>(&data, p.x());
    AppendRaw<float>(&data, p.y());
    AppendRaw<float>(&data, p.z());
    AppendRaw<float>(&data, 0.3f);
  }
  return data;
}

TEST(KittiReaderTest, SyntheticRingsBecomeRows) {
  TempDir dir;
  testing_util::RingCloud cloud = testing_util::MakeRingCloud(32, 1024, 10.0, -30.0);
  WriteBytes(dir.File("000001.bin"), KittiBytes(cloud.points));
  Result<Scan> r = ReadKittiBin(dir.File("000001.bin"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 32);
  EXPECT_NEAR(r->width, 1024, 1024 * 0.02);
  EXPECT_GE(r->CountValid(), static_cast<int>(cloud.points.size() * 0.98));
  EXPECT_TRUE(RowsRise(*r));
}

TEST(KittiReaderTest, SizeNotAMultipleOf16NamesOffset) {
  TempDir dir;
  std::string data = KittiBytes({Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(4, 5, 6)});
  data.resize(data.size() - 3);  // 29 bytes: the second record is cut
  const std::string path = dir.File("cut.bin");
  WriteBytes(path, data);
  Result<Scan> r = ReadKittiBin(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(r.status().message().find(path + ": byte 16: truncated point record"),
            std::string::npos)
      << r.status().message();
  WriteBytes(path, "");
  EXPECT_EQ(ReadKittiBin(path).status().code(), StatusCode::kInvalidArgument);
}

TEST(KittiReaderTest, PointsKeepTheFileOrder) {
  TempDir dir;
  const std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {-4, 5.5f, -6}, {0, 0, 0}};
  WriteBytes(dir.File("p.bin"), KittiBytes(pts));
  Result<std::vector<Eigen::Vector3f>> r = ReadKittiBinPoints(dir.File("p.bin"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ((*r)[i], pts[i]) << i;
  EXPECT_EQ(ReadKittiBinPoints(dir.File("missing.bin")).status().code(), StatusCode::kNotFound);
}

TEST(KittiReaderTest, SemanticKittiLabelsAreUint32PerPoint) {
  TempDir dir;
  std::string data;
  AppendRaw<uint32_t>(&data, 40);                // road
  AppendRaw<uint32_t>(&data, (7u << 16) | 10u);  // car, instance 7
  AppendRaw<uint32_t>(&data, 0xFFFFFFFFu);
  WriteBytes(dir.File("l.label"), data);
  Result<std::vector<uint32_t>> r = ReadSemanticKittiLabels(dir.File("l.label"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(*r, (std::vector<uint32_t>{40, (7u << 16) | 10u, 0xFFFFFFFFu}));
  data.resize(data.size() - 1);  // 11 bytes: the third label is cut
  const std::string path = dir.File("cut.label");
  WriteBytes(path, data);
  Result<std::vector<uint32_t>> cut = ReadSemanticKittiLabels(path);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(cut.status().message().find(path + ": byte 8: truncated label"), std::string::npos)
      << cut.status().message();
  EXPECT_EQ(ReadSemanticKittiLabels(dir.File("missing.label")).status().code(),
            StatusCode::kNotFound);
}

TEST(KittiReaderTest, RealSemanticKittiScan) {
  const std::string path =
      std::string(SILHOUETTE_SHARED_DATA) + "/lidar_semantickitti_sample/000000.bin";
  const std::string bytes = ReadBytes(path);
  ASSERT_EQ(bytes.size() % 16, 0u);
  const int n = static_cast<int>(bytes.size() / 16);
  float max_range = 0;
  for (int i = 0; i < n; ++i) {
    float p[3];
    std::memcpy(p, bytes.data() + 16 * i, 12);
    max_range = std::max(max_range, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
  }
  const auto t0 = std::chrono::steady_clock::now();
  Result<Scan> r = ReadKittiBin(path);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::printf("[ timing ] ReadKittiBin 000000.bin: %d x %d, %d of %d points kept, %.1f ms\n",
              r->width, r->height, r->CountValid(), n, ms);
  // HDL-64E (PROVENANCE.md): 64 rings; allow a partial ring at either end of the list.
  EXPECT_GE(r->height, 63);
  EXPECT_LE(r->height, 66);
  EXPECT_LE(r->CountValid(), n);
  // Real rings are not evenly sampled in azimuth, so some cells get two returns.
  EXPECT_GE(r->CountValid(), 0.85 * n);
  for (int i = 0; i < r->size(); ++i) {
    if (r->IsValid(i)) {
      ASSERT_LE(r->points[i].norm(), max_range * 1.0001f);
    }
  }
  EXPECT_TRUE(RowsRise(*r));
  EXPECT_TRUE(r->Validate().ok());
}

}  // namespace
}  // namespace silhouette
