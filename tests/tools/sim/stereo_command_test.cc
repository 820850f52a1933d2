// Runs the built `silhouette-sim stereo` and reads back what it wrote: the images, the
// mask, the calibration through the library's parser, the truth file; and its errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "silhouette/stereo/stereo_calibration.h"
#include "tests/testing/built_binary.h"

namespace silhouette::sim {
namespace {

testing::BinaryRun RunStereo(const std::string& args) {
  return testing::RunBuiltBinary(
      "silhouette-sim", "stereo --data " + std::string(SILHOUETTE_SHARED_DATA) + " " + args,
      /*merge_stderr=*/true);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class StereoCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(std::string(SILHOUETTE_SHARED_DATA) +
                                 "/meshes_sweethome3d/catalog.tsv")) {
      GTEST_SKIP() << "shared meshes not present";
    }
    dir_ = std::filesystem::temp_directory_path() /
           ("silhouette_sim_stereo_" + std::to_string(::getpid()));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(StereoCommandTest, WritesThePairMaskCalibrationAndTruth) {
  const testing::BinaryRun run =
      RunStereo("--object cup --condition occlusion --step 9 --seed 2 --out " + dir_.string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const cv::Mat left = cv::imread(Path("left.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat right = cv::imread(Path("right.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat mask = cv::imread(Path("mask.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat disparity = cv::imread(Path("disparity.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(left.size(), cv::Size(640, 480));
  EXPECT_EQ(left.type(), CV_8UC3);
  EXPECT_EQ(right.size(), cv::Size(640, 480));
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_GT(cv::countNonZero(mask), 1000);
  EXPECT_EQ(disparity.type(), CV_16UC1);

  Result<StereoCalibration> calibration =
      ParseOpenCvStereoCalibration(ReadAll(Path("calibration.yml")));
  ASSERT_TRUE(calibration.ok()) << calibration.status().ToString();
  EXPECT_EQ(calibration->fx, 525.0);
  EXPECT_NEAR(calibration->baseline_m, 0.12, 1e-12);
  EXPECT_EQ(calibration->width, 640);

  cv::FileStorage truth(Path("truth.yml"), cv::FileStorage::READ);
  ASSERT_TRUE(truth.isOpened());
  EXPECT_EQ(static_cast<std::string>(truth["object"]), "cup");
  EXPECT_EQ(static_cast<std::string>(truth["condition"]), "occlusion");
  const double occlusion = truth["occlusion_measured"];
  EXPECT_GT(occlusion, 0.18);
  EXPECT_LE(occlusion, 0.2 + 1e-9);
  EXPECT_GT(static_cast<double>(truth["true_scale_m"]), 0.1);
  // The disparity on the object is fx B / Z for Z near the distance.
  const double distance = truth["distance_m"];
  const cv::Point inside = [&] {
    for (int v = 0; v < mask.rows; ++v) {
      for (int u = 0; u < mask.cols; ++u) {
        if (mask.at<uint8_t>(v, u)) return cv::Point(u, v);
      }
    }
    return cv::Point(-1, -1);
  }();
  ASSERT_GE(inside.x, 0);
  const double d = disparity.at<uint16_t>(inside) / 256.0;
  EXPECT_NEAR(d, 525.0 * 0.12 / distance, 0.25 * 525.0 * 0.12 / distance);
}

TEST_F(StereoCommandTest, BadArgumentsGetAMessage) {
  testing::BinaryRun run = RunStereo("--object teapot --out " + dir_.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("unknown \"teapot\""), std::string::npos) << run.out;
  run = RunStereo("--object cup --condition roll --step 10 --out " + dir_.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("step"), std::string::npos) << run.out;
  run = RunStereo("--object cup --condition twist --out " + dir_.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("unknown \"twist\""), std::string::npos) << run.out;
}

}  // namespace
}  // namespace silhouette::sim
