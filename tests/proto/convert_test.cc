// proto/convert.h on organized clouds, poses, images and options: what the library gets
// back from what it sent, and the field each kind of bad message is refused for.
#include "proto/convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

namespace silhouette {
namespace {

// A 4 x 3 scan: a slanted plane 2-3 m ahead, two cells without a return.
Scan SmallScan() {
  Scan s;
  s.width = 4;
  s.height = 3;
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < s.width; ++c) {
      s.points.emplace_back(2.0f + 0.25f * c, 0.1f * c - 0.2f, 0.3f * r - 0.3f);
      s.valid.push_back(1);
    }
  }
  s.points[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  s.valid[5] = 0;
  s.points[10] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  s.valid[10] = 0;
  s.pose.position = Eigen::Vector3d(1, 2, 0.5);
  s.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  return s;
}

// The refusal's code is InvalidArgument and its message starts with `field`.
void ExpectRefused(const Status& s, const std::string& field) {
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.message().rfind(field, 0), 0u) << "want '" << field << "...', got " << s.message();
}

TEST(ConvertTest, AScanComesBackAsItWasSent) {
  const Scan sent = SmallScan();
  v1::PointCloud cloud;
  ScanToProto(sent, &cloud);
  EXPECT_EQ(cloud.point_step(), 12u);
  EXPECT_FALSE(cloud.is_dense());
  Result<ScanFromWire> got = ScanFromProto(cloud, ConvertLimits());
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->wire_points, 12);
  ASSERT_EQ(got->scan.width, sent.width);
  ASSERT_EQ(got->scan.height, sent.height);
  for (int i = 0; i < sent.size(); ++i) {
    const int j = static_cast<int>(got->WireToScanIndex(i));
    ASSERT_GE(j, 0);
    EXPECT_EQ(got->scan.valid[j], sent.valid[i]) << i;
    if (sent.valid[i]) {
      EXPECT_EQ(got->scan.points[j], sent.points[i]) << i;
    }
  }
  EXPECT_EQ(got->scan.CountValid(), 10);
  EXPECT_TRUE(got->scan.pose.position.isApprox(sent.pose.position));
  EXPECT_TRUE(got->scan.pose.orientation.isApprox(sent.pose.orientation, 1e-12));
}

TEST(ConvertTest, BadCloudsAreRefusedNamingTheField) {
  v1::PointCloud good;
  ScanToProto(SmallScan(), &good);
  auto refused = [&](auto edit, const std::string& field, ConvertLimits limits = {}) {
    v1::PointCloud c = good;
    edit(&c);
    ExpectRefused(ScanFromProto(c, limits).status(), field);
  };
  refused([](v1::PointCloud* c) { c->set_width(0); }, "scan.width");
  refused([](v1::PointCloud* c) { c->set_height(0); }, "scan.height");
  refused([](v1::PointCloud* c) { c->set_is_bigendian(true); }, "scan.is_bigendian");
  refused([](v1::PointCloud* c) { c->mutable_fields()->RemoveLast(); }, "scan.fields");
  refused([](v1::PointCloud* c) { c->set_row_step(7); }, "scan.row_step");
  refused([](v1::PointCloud* c) { c->mutable_data()->resize(100); }, "scan.data");
  ConvertLimits tiny;
  tiny.max_points = 11;
  refused([](v1::PointCloud*) {}, "scan", tiny);
  refused(
      [](v1::PointCloud* c) {
        const float far = 5000;
        c->mutable_data()->replace(0, 4, reinterpret_cast<const char*>(&far), 4);
      },
      "scan.data");
  refused(
      [](v1::PointCloud* c) {
        const float inf = std::numeric_limits<float>::infinity();
        c->mutable_data()->replace(12, 4, reinterpret_cast<const char*>(&inf), 4);
      },
      "scan.data");
  refused(
      [](v1::PointCloud* c) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (size_t at = 0; at < c->data().size(); at += 4) {
          c->mutable_data()->replace(at, 4, reinterpret_cast<const char*>(&nan), 4);
        }
      },
      "scan");
}

// An organized 3 x 2 ASCII PCD, top row first as cameras write it, one point without a
// return.
std::string SmallPcd() {
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA ascii\n"
         "2 0.5 1.0\n2 0 1.0\n2 -0.5 1.0\n"
         "2 0.5 0.2\nnan nan nan\n2 -0.5 0.2\n";
}

TEST(ConvertTest, AScanFileIsReadByTheServersReadersKeepingTheFilesPointOrder) {
  v1::ScanFile file;
  file.set_format("PCD");
  file.set_data(SmallPcd());
  Result<ScanFromWire> got = ScanFromFileProto(file, ConvertLimits());
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->scan.width, 3);
  EXPECT_EQ(got->scan.height, 2);
  EXPECT_EQ(got->scan.CountValid(), 5);
  ASSERT_EQ(got->wire_points, 6);
  // Each of the file's points, by its place in the file, finds its own coordinates.
  const float z_of_file_point[6] = {1.0f, 1.0f, 1.0f, 0.2f, NAN, 0.2f};
  const float y_of_file_point[6] = {0.5f, 0.0f, -0.5f, 0.5f, NAN, -0.5f};
  for (int i = 0; i < 6; ++i) {
    const int64_t cell = got->WireToScanIndex(i);
    if (i == 4) {
      EXPECT_TRUE(cell < 0 || !got->scan.valid[cell]) << "the point without a return";
      continue;
    }
    ASSERT_GE(cell, 0) << i;
    EXPECT_FLOAT_EQ(got->scan.points[cell].z(), z_of_file_point[i]) << i;
    EXPECT_FLOAT_EQ(got->scan.points[cell].y(), y_of_file_point[i]) << i;
  }
  // The lowest elevation comes first, as for a cloud.
  EXPECT_LT(got->scan.points[0].z(), got->scan.points[3].z());
}

TEST(ConvertTest, BadScanFilesAreRefusedNamingTheField) {
  v1::ScanFile file;
  file.set_format("pcd");
  ExpectRefused(ScanFromFileProto(file, ConvertLimits(), "scan_file").status(),
                "scan_file.data: empty");
  file.set_data(SmallPcd());
  file.set_format("xyz");
  ExpectRefused(ScanFromFileProto(file, ConvertLimits(), "scan_file").status(),
                "scan_file: unknown scan file format 'xyz'");
  file.set_format("pcd");
  file.set_data(SmallPcd().substr(0, 60));
  ExpectRefused(ScanFromFileProto(file, ConvertLimits(), "scan_file").status(), "scan_file");
  file.set_data(SmallPcd());
  ConvertLimits small;
  small.max_points = 4;
  ExpectRefused(ScanFromFileProto(file, small, "scan_file").status(), "scan_file");
  v1::PointCloud cloud;
  ScanToProto(SmallScan(), &cloud);
  ExpectRefused(ScanFromCloudOrFile(&cloud, &file, ConvertLimits(), "scan", "scan_file").status(),
                "scan: set together with scan_file");
  ExpectRefused(
      ScanFromCloudOrFile(nullptr, nullptr, ConvertLimits(), "scan", "scan_file").status(),
      "scan: missing");
  EXPECT_TRUE(ScanFromCloudOrFile(nullptr, &file, ConvertLimits(), "scan", "scan_file").ok());
  EXPECT_TRUE(ScanFromCloudOrFile(&cloud, nullptr, ConvertLimits(), "scan", "scan_file").ok());
}

TEST(ConvertTest, PosesRoundTripAndBadOnesAreRefused) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(-3, 4.5, 0.25);
  v1::Pose wire;
  PoseToProto(pose, &wire);
  Result<Eigen::Isometry3d> back = PoseFromProto(wire, "views[0]");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->isApprox(pose, 1e-12));
  // An unset orientation is the identity.
  v1::Pose unset;
  EXPECT_TRUE(PoseFromProto(unset, "p")->isApprox(Eigen::Isometry3d::Identity()));

  v1::Pose bad = wire;
  bad.mutable_orientation()->set_w(3);
  ExpectRefused(PoseFromProto(bad, "views[0]").status(), "views[0].orientation");
  bad = wire;
  bad.mutable_position()->set_x(std::nan(""));
  ExpectRefused(PoseFromProto(bad, "views[0]").status(), "views[0].position");
  bad = wire;
  bad.mutable_position()->set_z(2e6);
  ExpectRefused(PoseFromProto(bad, "views[0]").status(), "views[0].position");
}

TEST(ConvertTest, GrayImagesRoundTripAsPngOrRaw) {
  cv::Mat1b image(7, 9);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) image(y, x) = static_cast<uchar>(17 * x + 29 * y);
  }
  v1::GrayImage png;
  GrayImageToProto(image, &png);
  ASSERT_TRUE(png.has_png());
  Result<cv::Mat1b> back = GrayImageFromProto(png, "silhouette");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(cv::countNonZero(*back != image), 0);

  v1::GrayImage raw;
  raw.set_width(9);
  raw.set_height(7);
  raw.set_raw(std::string(reinterpret_cast<const char*>(image.data), image.total()));
  back = GrayImageFromProto(raw, "silhouette");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(cv::countNonZero(*back != image), 0);

  v1::GrayImage short_raw = raw;
  short_raw.mutable_raw()->resize(10);
  ExpectRefused(GrayImageFromProto(short_raw, "silhouette").status(), "silhouette.raw");
  v1::GrayImage garbage;
  garbage.set_png("not a png");
  ExpectRefused(GrayImageFromProto(garbage, "silhouette").status(), "silhouette.png");
  ExpectRefused(GrayImageFromProto(v1::GrayImage(), "silhouette").status(), "silhouette");
}

TEST(ConvertTest, OptionsReachTheDetectorAndBadOnesAreRefused) {
  v1::RecognizeOptions options;
  options.set_min_margin(0.75);
  options.add_descriptors("zernike");
  options.add_descriptors("eigen_css");
  PoseToProto(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1)), options.add_views());
  Detector::Options run;
  ASSERT_TRUE(ApplyRecognizeOptions(options, &run).ok());
  EXPECT_DOUBLE_EQ(run.min_margin, 0.75);
  ASSERT_EQ(run.descriptors_to_use.size(), 2u);
  EXPECT_EQ(run.descriptors_to_use[0], DescriptorKind::kZernike);
  EXPECT_EQ(run.descriptors_to_use[1], DescriptorKind::kEigenCss);
  ASSERT_EQ(run.views.size(), 1u);
  EXPECT_DOUBLE_EQ(run.views[0].translation().z(), 1);

  v1::RecognizeOptions bad = options;
  bad.set_descriptors(1, "sift");
  ExpectRefused(ApplyRecognizeOptions(bad, &run), "options.descriptors[1]");
  bad = options;
  bad.set_min_margin(std::numeric_limits<double>::infinity());
  ExpectRefused(ApplyRecognizeOptions(bad, &run), "options.min_margin");
  bad = options;
  for (int i = 0; i < 16; ++i) *bad.add_views() = options.views(0);
  ExpectRefused(ApplyRecognizeOptions(bad, &run), "options.views");
}

}  // namespace
}  // namespace silhouette
