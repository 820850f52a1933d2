// ModelPalette (Byeon 2010 sec. 3.1.2): the 30 model colours and nearest-colour
// assignment, brute force against the lookup table.
#include "silhouette/stereo/colour/model_palette.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

namespace silhouette {
namespace {

double Hue(const Rgb& c) {  // degrees, [0, 360)
  const double mx = c.maxCoeff(), mn = c.minCoeff(), d = mx - mn;
  double h = 0;
  if (mx == c.x())
    h = std::fmod((c.y() - c.z()) / d, 6.0);
  else if (mx == c.y())
    h = (c.z() - c.x()) / d + 2;
  else
    h = (c.x() - c.y()) / d + 4;
  return std::fmod(60 * h + 360, 360);
}

TEST(ModelPaletteTest, HasThirtyDistinctColoursOverHueSaturationValueAndGreys) {
  const ModelPalette& p = ModelPalette::Default();
  ASSERT_EQ(p.size(), 30);
  std::set<std::array<uint8_t, 3>> distinct;
  std::set<std::string> names;
  int greys = 0;
  std::set<int> hue_sectors, values;
  bool pale = false, dark = false;
  for (int i = 0; i < p.size(); ++i) {
    distinct.insert(p.colour(i).rgb);
    names.insert(p.colour(i).name);
    const Rgb c = p.rgb(i);
    const double mx = c.maxCoeff(), mn = c.minCoeff();
    if (mx == mn) {
      ++greys;
      values.insert(static_cast<int>(mx));
      continue;
    }
    hue_sectors.insert(static_cast<int>(Hue(c) / 60));
    pale = pale || (mx == 255 && mn >= 100);  // low saturation, high value
    dark = dark || (mx <= 160);               // full saturation, low value
  }
  EXPECT_EQ(distinct.size(), 30u);
  EXPECT_EQ(names.size(), 30u);
  EXPECT_GE(greys, 3);
  EXPECT_TRUE(values.count(0) && values.count(255)) << "black and white";
  EXPECT_EQ(hue_sectors.size(), 6u) << "every 60 deg of hue";
  EXPECT_TRUE(pale);
  EXPECT_TRUE(dark);
}

TEST(ModelPaletteTest, EachColourAssignsToItselfAndAPerturbedOneToTheNearest) {
  const ModelPalette& p = ModelPalette::Default();
  double min_gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.Assign(p.rgb(i)), i) << p.colour(i).name;
    for (int j = i + 1; j < p.size(); ++j)
      min_gap = std::min(min_gap, (p.rgb(i) - p.rgb(j)).norm());
  }
  // Within half the smallest gap of a colour, that colour is nearest; also via the table.
  cv::RNG rng(7);
  for (int i = 0; i < p.size(); ++i) {
    Rgb dir(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    const Rgb x = (p.rgb(i) + 0.45 * min_gap * dir.normalized()).cwiseMax(0).cwiseMin(255);
    EXPECT_EQ(p.Assign(x), i) << p.colour(i).name;
  }
  // Named cases: a dull red is red, a dim red maroon, a pale grey-blue light blue.
  EXPECT_EQ(p.colour(p.Assign(Rgb(200, 30, 30))).name, "red");
  EXPECT_EQ(p.colour(p.Assign(Rgb(140, 21, 21))).name, "maroon");
  EXPECT_EQ(p.colour(p.Assign(Rgb(150, 150, 230))).name, "light blue");
  EXPECT_EQ(p.colour(p.Assign(Rgb(140, 80, 20))).name, "brown");
}

// Every pixel of `bgr` through AssignImage against Assign on the same colour.
int Disagreements(const ModelPalette& p, const cv::Mat& bgr) {
  const cv::Mat index = *p.AssignImage(bgr);
  int bad = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      bad += index.at<uint8_t>(y, x) != p.Assign(Rgb(c[2], c[1], c[0]));
    }
  }
  return bad;
}

TEST(ModelPaletteTest, LookupTableAgreesWithBruteForce) {
  cv::Mat random(512, 512, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(random, cv::RNG::UNIFORM, 0, 256);
  // Every colour with channels on a step of 5 (52^3), cell edges included.
  cv::Mat grid(52 * 52, 52, CV_8UC3);
  for (int r = 0; r < 52; ++r) {
    for (int g = 0; g < 52; ++g) {
      for (int b = 0; b < 52; ++b)
        grid.at<cv::Vec3b>(r * 52 + g, b) = cv::Vec3b(5 * b, 5 * g, 5 * r);
    }
  }
  for (int bits : {4, 6, 7}) {
    ModelPalette::Params params;
    params.lut_bits = bits;
    const Result<ModelPalette> p = ModelPalette::Create(ThesisModelColours(), params);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(Disagreements(*p, random), 0) << "lut_bits " << bits;
    EXPECT_EQ(Disagreements(*p, grid), 0) << "lut_bits " << bits;
    // Coarser tables leave more cells on Voronoi borders (measured: 59 %, 17 %, 5.5 %).
    EXPECT_GT(p->FallbackCellFraction(), 0.0);
    EXPECT_LT(p->FallbackCellFraction(), bits >= 6 ? 0.2 : 1.0);
  }
}

TEST(ModelPaletteTest, TiesGoToTheLowerIndexInBothPaths) {
  // White and black: their midpoint is an exact tie (the lower index wins), and pixels
  // one step to either side go to the nearer, in the table's fallback cells too.
  const Result<ModelPalette> p =
      ModelPalette::Create({{"white", {255, 255, 255}}, {"black", {0, 0, 0}}}, {});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->Assign(Rgb(127.5, 127.5, 127.5)), 0);
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(128, 128, 127);  // nearer white
  bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(127, 127, 128);  // nearer black
  EXPECT_EQ(Disagreements(*p, bgr), 0);
  EXPECT_EQ((*p->AssignImage(bgr)).at<uint8_t>(0, 0), 0);
  EXPECT_EQ((*p->AssignImage(bgr)).at<uint8_t>(0, 1), 1);
}

TEST(ModelPaletteTest, BadInputsAreInvalidArgument) {
  const ModelPalette& p = ModelPalette::Default();
  EXPECT_EQ(p.AssignImage(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  const Result<cv::Mat> grey = p.AssignImage(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(grey.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(grey.status().message().find("CV_8UC3"), std::string::npos) << grey.status().message();
  EXPECT_EQ(p.AssignImage(cv::Mat(4, 4, CV_32FC3)).status().code(), StatusCode::kInvalidArgument);
  ModelPalette::Params bad;
  bad.lut_bits = 9;
  const Status s = ModelPalette::Create(ThesisModelColours(), bad).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("lut_bits"), std::string::npos);
  EXPECT_EQ(ModelPalette::Create({}, {}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
