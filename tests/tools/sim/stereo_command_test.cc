// Runs the built `silhouette-sim stereo` and reads back what it wrote: the images, the
// mask, the calibration through the library's parser, the truth file, and the known
// figures of a seeded pair; and its errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "silhouette/stereo/stereo_calibration.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"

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
  // Known figures of this command (--threads 2 renders the same bytes); the end of the
  // line holds times.
  EXPECT_TRUE(testing::FiguresMatch(
      run.out.substr(0, run.out.find("; Embree build")),
      "wrote " + dir_.string() +
          "/{left,right,mask,disparity}.png, calibration.yml, truth.yml: cup "
          "(cup/KatorLegaz__coffee-mug/coffee-mug.obj) occlusion step 9; distance 0.600 m "
          "(base 0.600), true scale 0.1416 m, 5607 object pixels, occlusion 0.200"));
  const cv::Mat left = cv::imread(Path("left.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat right = cv::imread(Path("right.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat mask = cv::imread(Path("mask.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat disparity = cv::imread(Path("disparity.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(left.size(), cv::Size(640, 480));
  EXPECT_EQ(left.type(), CV_8UC3);
  EXPECT_EQ(right.size(), cv::Size(640, 480));
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(mask), 5607);
  EXPECT_EQ(disparity.type(), CV_16UC1);
  // The rendered pixels: the images' mean colours (a shading or texture change moves them
  // by far more than a few pixels' last bit would).
  const cv::Scalar left_mean = cv::mean(left), right_mean = cv::mean(right);
  const double known_left[] = {119.662695, 98.458932, 129.153848};  // B, G, R
  const double known_right[] = {118.597669, 95.567686, 126.448717};
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(left_mean[c], known_left[c], 1e-3) << c;
    EXPECT_NEAR(right_mean[c], known_right[c], 1e-3) << c;
  }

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
  // The target 0.2 hidden, met to a pixel's share of the object.
  EXPECT_NEAR(static_cast<double>(truth["occlusion_measured"]), 0.19991438, 1e-6);
  EXPECT_NEAR(static_cast<double>(truth["true_scale_m"]), 0.14164267, 0.14164267 * 1e-4);
  EXPECT_EQ(static_cast<int>(truth["target_pixels"]), 5607);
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
  EXPECT_EQ(inside, cv::Point(362, 215));  // known, as the disparity there (1/256 px)
  EXPECT_NEAR(d, 27906 / 256.0, 1.01 / 256);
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
