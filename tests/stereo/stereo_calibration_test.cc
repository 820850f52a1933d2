#include "silhouette/stereo/stereo_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <sstream>
#include <string>

namespace silhouette {
namespace {

const std::string kSamples = std::string(SILHOUETTE_SHARED_DATA) + "/opencv_samples_stereo";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectInvalid(const Result<StereoCalibration>& r, const std::string& field) {
  ASSERT_FALSE(r.ok()) << "expected an error naming " << field;
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status().ToString();
  EXPECT_NE(r.status().message().find(field), std::string::npos) << r.status().ToString();
}

// camera_calibration's stereo output for one camera (no "%YAML" directive), with the
// right camera's Tx = -fx * baseline in projection_matrix.data[3].
std::string RosCameraInfo(const std::string& name, double tx, double fx = 535.8, int width = 640) {
  std::ostringstream s;
  s.precision(17);
  s << "image_width: " << width << "\n"
    << "image_height: 480\n"
    << "camera_name: narrow_stereo/" << name << "\n"
    << "camera_matrix:\n  rows: 3\n  cols: 3\n"
    << "  data: [531.2, 0, 318.4, 0, 531.9, 243.1, 0, 0, 1]\n"
    << "distortion_model: plumb_bob\n"
    << "distortion_coefficients:\n  rows: 1\n  cols: 5\n"
    << "  data: [-0.28, 0.07, 0.0004, -0.0002, 0]\n"
    << "rectification_matrix:\n  rows: 3\n  cols: 3\n"
    << "  data: [0.9999, 0.0069, -0.0089, -0.0069, 0.9999, 0.0011, 0.0089, -0.0010, 0.9999]\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n"
    << "  data: [" << fx << ", 0, 320.5, " << tx << ", 0, " << fx << ", 240.25, 0, 0, 0, 1, 0]\n";
  return s.str();
}

TEST(StereoCalibrationTest, RealOpenCvIntrinsicsAloneNameTheMissingT) {
  const std::string path = kSamples + "/intrinsics.yml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  ExpectInvalid(ParseOpenCvStereoCalibration(ReadText(path)), "calibration.T");
}

TEST(StereoCalibrationTest, RealOpenCvIntrinsicsWithTranslation) {
  const std::string path = kSamples + "/intrinsics.yml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  // stereoCalibrate's T (3x1) appended to the sample's M1, D1, M2, D2.
  const std::string text = ReadText(path) +
                           "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n"
                           "   data: [ -1.2e-01, 3.0e-03, -4.0e-03 ]\n";
  Result<StereoCalibration> c = ParseOpenCvStereoCalibration(text);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  // The values written in intrinsics.yml's M1.
  EXPECT_DOUBLE_EQ(c->fx, 5.3480326845051309e+02);
  EXPECT_DOUBLE_EQ(c->fy, 5.3480326845051309e+02);
  EXPECT_DOUBLE_EQ(c->cx, 3.3568643204394891e+02);
  EXPECT_DOUBLE_EQ(c->cy, 2.4066183054066337e+02);
  EXPECT_NEAR(c->baseline_m, std::sqrt(0.12 * 0.12 + 0.003 * 0.003 + 0.004 * 0.004), 1e-15);
  EXPECT_EQ(c->width, 0);  // intrinsics.yml has no image size
}

TEST(StereoCalibrationTest, RealSingleCameraFileIsNotAStereoCalibration) {
  const std::string path = kSamples + "/left_intrinsics.yml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  ExpectInvalid(ParseOpenCvStereoCalibration(ReadText(path)), "found neither");
}

// stereoRectify on the sample's real intrinsics, written as the stereo_calib sample
// writes extrinsics.yml, in YAML, XML and JSON.
TEST(StereoCalibrationTest, StereoRectifyOutputOfRealIntrinsics) {
  const std::string path = kSamples + "/intrinsics.yml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  cv::FileStorage in(path, cv::FileStorage::READ);
  cv::Mat m1, d1, m2, d2;
  in["M1"] >> m1;
  in["D1"] >> d1;
  in["M2"] >> m2;
  in["D2"] >> d2;
  ASSERT_FALSE(m1.empty() || m2.empty());
  const double baseline = 0.12;
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), r);
  const cv::Mat t = (cv::Mat_<double>(3, 1) << -0.1199, 0.002, -0.0041);
  const cv::Mat t_scaled = t * (baseline / cv::norm(t));
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(m1, d1, m2, d2, cv::Size(640, 480), r, t_scaled, r1, r2, p1, p2, q);
  for (const char* ext : {".yml", ".xml", ".json"}) {
    cv::FileStorage out(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << "R" << r << "T" << t_scaled << "R1" << r1 << "R2" << r2 << "P1" << p1 << "P2" << p2
        << "Q" << q;
    Result<StereoCalibration> c = ParseOpenCvStereoCalibration(out.releaseAndGetString());
    ASSERT_TRUE(c.ok()) << ext << ": " << c.status().ToString();
    EXPECT_DOUBLE_EQ(c->fx, p1.at<double>(0, 0)) << ext;
    EXPECT_DOUBLE_EQ(c->cx, p1.at<double>(0, 2)) << ext;
    EXPECT_DOUBLE_EQ(c->cy, p1.at<double>(1, 2)) << ext;
    EXPECT_NEAR(c->baseline_m, baseline, 1e-9) << ext;
  }
}

TEST(StereoCalibrationTest, OpenCvErrorsNameTheNode) {
  const std::string p1 =
      "P1: !!opencv-matrix\n   rows: 3\n   cols: 4\n   dt: d\n"
      "   data: [ 500., 0., 320., 0., 0., 500., 240., 0., 0., 0., 1., 0. ]\n";
  auto p2 = [](const std::string& data, int cols = 4) {
    return "P2: !!opencv-matrix\n   rows: 3\n   cols: " + std::to_string(cols) +
           "\n   dt: d\n   data: [ " + data + " ]\n";
  };
  const std::string good = "500., 0., 320., -60., 0., 500., 240., 0., 0., 0., 1., 0.";
  Result<StereoCalibration> ok = ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 + p2(good));
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_NEAR(ok->baseline_m, 0.12, 1e-15);

  ExpectInvalid(ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1), "calibration.P2: missing");
  ExpectInvalid(ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                             p2("500., 0., 320., 0., 500., 240., 0., 0., 1.", 3)),
                "calibration.P2: must be 3x4");
  ExpectInvalid(
      ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                   p2("500., 0., 320., 60., 0., 500., 240., 0., 0., 0., 1., 0.")),
      "calibration.P2(0,3)");
  ExpectInvalid(
      ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                   p2("500., 0., 320., 0., 0., 500., 240., -60., 0., 0., 1., 0.")),
      "calibration.P2(1,3)");
  ExpectInvalid(
      ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                   p2("500., 0., 330., -60., 0., 500., 240., 0., 0., 0., 1., 0.")),
      "principal point");
  ExpectInvalid(
      ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                   p2("501., 0., 320., -60., 0., 501., 240., 0., 0., 0., 1., 0.")),
      "focal length");
  ExpectInvalid(
      ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 +
                                   p2("500., 0., 320., .nan, 0., 500., 240., 0., 0., 0., 1., 0.")),
      "calibration.P2: element 3 is not finite");
  ExpectInvalid(ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 + p2(good) + "image_width: 640\n"),
                "calibration.image_height: missing");
  ExpectInvalid(ParseOpenCvStereoCalibration("%YAML:1.0\n" + p1 + p2(good) +
                                             "image_width: -640\nimage_height: 480\n"),
                "calibration.image_width");
  ExpectInvalid(ParseOpenCvStereoCalibration(""), "calibration: empty");
  ExpectInvalid(ParseOpenCvStereoCalibration("%YAML:1.0\nP1: [1, 2\n"), "calibration");
  ExpectInvalid(ParseOpenCvStereoCalibration("<opencv_storage><P1>"), "calibration");
}

TEST(StereoCalibrationTest, RosCameraInfoPair) {
  const double fx = 535.8, baseline = 0.12;
  for (const std::string& header : {std::string(), std::string("%YAML:1.0\n")}) {
    Result<StereoCalibration> c = ParseRosCameraInfoPair(
        header + RosCameraInfo("left", 0), header + RosCameraInfo("right", -fx * baseline));
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_DOUBLE_EQ(c->fx, fx);
    EXPECT_DOUBLE_EQ(c->fy, fx);
    EXPECT_DOUBLE_EQ(c->cx, 320.5);
    EXPECT_DOUBLE_EQ(c->cy, 240.25);
    EXPECT_NEAR(c->baseline_m, baseline, 1e-12);
    EXPECT_EQ(c->width, 640);
    EXPECT_EQ(c->height, 480);
  }
}

// What `rostopic echo` prints for a CameraInfo message (flow lists, upper-case keys,
// "---" after the message).
std::string Ros1Echo(double tx) {
  std::ostringstream s;
  s << "header: \n  seq: 7\n  stamp: \n    secs: 1700000000\n    nsecs: 5000\n"
    << "  frame_id: \"camera_optical\"\nheight: 480\nwidth: 640\n"
    << "distortion_model: \"plumb_bob\"\nD: [0.0, 0.0, 0.0, 0.0, 0.0]\n"
    << "K: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0]\n"
    << "R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n"
    << "P: [500.0, 0.0, 320.0, " << tx << ", 0.0, 500.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n"
    << "binning_x: 0\nbinning_y: 0\nroi: \n  x_offset: 0\n  y_offset: 0\n  height: 0\n"
    << "  width: 0\n  do_rectify: False\n---\n";
  return s.str();
}

// What `ros2 topic echo` prints: lower-case keys, block lists at the key's indentation.
std::string Ros2Echo(double tx) {
  std::ostringstream s;
  s << "header:\n  stamp:\n    sec: 1700000000\n    nanosec: 5000\n  frame_id: left\n"
    << "height: 480\nwidth: 640\ndistortion_model: plumb_bob\nd:\n- 0.0\n- 0.0\n"
    << "k:\n- 500.0\n- 0.0\n- 320.0\n- 0.0\n- 500.0\n- 240.0\n- 0.0\n- 0.0\n- 1.0\np:\n";
  for (double v : {500.0, 0.0, 320.0, tx, 0.0, 500.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0}) {
    s << "- " << v << "\n";
  }
  s << "binning_x: 0\nbinning_y: 0\nroi:\n  x_offset: 0\n  do_rectify: false\n---\n";
  return s.str();
}

TEST(StereoCalibrationTest, RosCameraInfoMessageDumps) {
  Result<StereoCalibration> c = ParseRosCameraInfoPair(Ros1Echo(0), Ros1Echo(-45));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_NEAR(c->baseline_m, 0.09, 1e-15);
  EXPECT_EQ(c->width, 640);
  EXPECT_EQ(c->height, 480);
  // Two messages in one dump: the first counts.
  c = ParseRosCameraInfoPair(Ros1Echo(0), Ros1Echo(-45) + Ros1Echo(-90));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_NEAR(c->baseline_m, 0.09, 1e-15);
  auto block = Ros2Echo;
  Result<StereoCalibration> c2 = ParseRosCameraInfoPair(block(0), block(-60));
  ASSERT_TRUE(c2.ok()) << c2.status().ToString();
  EXPECT_NEAR(c2->baseline_m, 0.12, 1e-15);
}

TEST(StereoCalibrationTest, RosErrorsNameTheFileAndField) {
  const std::string left = RosCameraInfo("left", 0);
  const std::string right = RosCameraInfo("right", -64.3);
  ASSERT_TRUE(ParseRosCameraInfoPair(left, right).ok());
  ExpectInvalid(ParseRosCameraInfoPair(left, "image_width: 640\nimage_height: 480\n"),
                "right.projection_matrix: missing");
  ExpectInvalid(ParseRosCameraInfoPair("", right), "left: empty");
  ExpectInvalid(ParseRosCameraInfoPair(left, RosCameraInfo("right", +64.3)),
                "right.projection_matrix(0,3)");
  ExpectInvalid(ParseRosCameraInfoPair(left, RosCameraInfo("right", -64.3, 540.0)),
                "right.projection_matrix");
  ExpectInvalid(ParseRosCameraInfoPair(left, RosCameraInfo("right", -64.3, 535.8, 1280)),
                "right.image_width");
  std::string short_data = right;
  short_data.replace(short_data.find("240.25, 0, 0, 0, 1, 0]"), 22, "240.25]");
  ExpectInvalid(ParseRosCameraInfoPair(left, short_data), "right.projection_matrix.data");
  std::string word = right;
  word.replace(word.find("240.25"), 6, "cy");
  ExpectInvalid(ParseRosCameraInfoPair(left, word),
                "right.projection_matrix.data: element 6 is not a number");
  std::string bad_size = left;
  bad_size.replace(bad_size.find("image_width: 640"), 16, "image_width: wide");
  ExpectInvalid(ParseRosCameraInfoPair(bad_size, right), "left.image_width");
}

TEST(StereoCalibrationTest, ValidateNamesTheField) {
  const StereoCalibration good{500, 500, 320, 240, 0.12, 640, 480};
  EXPECT_TRUE(good.Validate().ok());
  auto expect_field = [](StereoCalibration c, const std::string& field) {
    const Status s = c.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << field;
    EXPECT_NE(s.message().find(field), std::string::npos) << s.ToString();
  };
  StereoCalibration c = good;
  c.fx = 0;
  expect_field(c, "calibration.fx");
  c = good;
  c.fy = std::numeric_limits<double>::quiet_NaN();
  expect_field(c, "calibration.fy");
  c = good;
  c.cx = std::numeric_limits<double>::infinity();
  expect_field(c, "calibration.cx");
  c = good;
  c.baseline_m = -0.12;
  expect_field(c, "calibration.baseline_m");
  c = good;
  c.height = 0;
  expect_field(c, "calibration.width");
  c = good;
  c.width = -1;
  expect_field(c, "calibration.width");
}

TEST(StereoCalibrationTest, CheckImageSize) {
  StereoCalibration c{500, 500, 320, 240, 0.12, 640, 480};
  EXPECT_TRUE(c.CheckImageSize({640, 480}).ok());
  const Status s = c.CheckImageSize({320, 240});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("320x240"), std::string::npos) << s.ToString();
  c.width = c.height = 0;
  EXPECT_TRUE(c.CheckImageSize({320, 240}).ok());
}

TEST(StereoCalibrationTest, TriangulationRoundTrip) {
  const StereoCalibration c{535.9, 536.2, 320.3, 240.7, 0.12, 640, 480};
  // The rectified projection matrices of the same rig, for OpenCV's triangulation.
  const cv::Matx34d p1(c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0);
  const cv::Matx34d p2(c.fx, 0, c.cx, -c.fx * c.baseline_m, 0, c.fy, c.cy, 0, 0, 0, 1, 0);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.2, 1.5), Eigen::Vector3d(-0.7, 0.4, 0.6),
                                   Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(1.3, 0.9, 9.5)}) {
    const double v = c.fy * x.y() / x.z() + c.cy;
    const cv::Point2d left(c.fx * x.x() / x.z() + c.cx, v);
    const cv::Point2d right(c.fx * (x.x() - c.baseline_m) / x.z() + c.cx, v);
    Result<Eigen::Vector3d> got = c.Triangulate(left, right);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_LT((*got - x).norm(), 1e-9) << got->transpose() << " vs " << x.transpose();

    cv::Mat raw;
    cv::triangulatePoints(p1, p2, cv::Mat(cv::Vec2d(left.x, left.y)),
                          cv::Mat(cv::Vec2d(right.x, right.y)), raw);
    cv::Mat1d h;
    raw.convertTo(h, CV_64F);
    const Eigen::Vector3d cv_point(h(0) / h(3), h(1) / h(3), h(2) / h(3));
    EXPECT_LT((*got - cv_point).norm(), 1e-6) << cv_point.transpose();
  }
}

TEST(StereoCalibrationTest, TriangulationRejectsBadInput) {
  const StereoCalibration c{500, 500, 320, 240, 0.12, 0, 0};
  for (const cv::Point2d& right : {cv::Point2d(300, 200), cv::Point2d(301, 200)}) {
    const Result<Eigen::Vector3d> r = c.Triangulate({300, 200}, right);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("disparity"), std::string::npos);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.Triangulate({nan, 200}, {250, 200}).ok());
  EXPECT_FALSE(c.Triangulate({300, 200}, {250, nan}).ok());
  StereoCalibration bad = c;
  bad.baseline_m = 0;
  const Result<Eigen::Vector3d> r = bad.Triangulate({300, 200}, {250, 200});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("calibration.baseline_m"), std::string::npos);
}

}  // namespace
}  // namespace silhouette
