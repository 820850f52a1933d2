// ColourClusterer and ColourSegmenter (Byeon 2010 sec. 3.1) on drawn scenes: a two-colour
// "bottle" (green body, blue cap, flat colours as a non-textured object) on a cluttered
// background of many colours, with sensor noise; the test scene moves the object, changes
// the clutter, the illumination (the whole image scaled by a gain) and occludes it.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/stereo/colour/colour_clusterer.h"
#include "silhouette/stereo/colour/colour_segmenter.h"
#include "silhouette/stereo/colour/image_noise.h"
#include "silhouette/stereo/colour/shaded_match.h"

namespace silhouette {
namespace {

// The object's colours (R, G, B) and the clutter's: none of the clutter lies within
// the segmenter's default tolerance (30) of the object colours' gain segments.
const Rgb kBody(30, 160, 40);
const Rgb kCap(30, 50, 210);
const std::vector<Rgb> kClutter = {{200, 40, 40},  {220, 200, 50}, {128, 128, 128}, {230, 230, 230},
                                   {100, 30, 160}, {230, 130, 30}, {90, 60, 30},    {60, 200, 210},
                                   {50, 50, 50},   {240, 170, 190}};
const Rgb kBackdrop(200, 190, 170);
constexpr double kNoiseSigma = 6;  // per channel, 8-bit units

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.z(), c.y(), c.x()); }

struct Scene {
  cv::Mat bgr;
  cv::Mat object;   // CV_8UC1 255: the whole object (body and cap)
  cv::Mat visible;  // object minus the occluder
  cv::Mat body, cap;
};

struct SceneSpec {
  cv::Point at{220, 150};  // top-left of the cap's column
  int clutter_seed = 1;
  double gain = 1.0;    // illumination: the whole image scaled
  double occluded = 0;  // share of the object's area covered from the right
  Rgb body = kBody;
  Rgb cap = kCap;
  // A panel of this colour filling the image right of the body from its top to its
  // bottom, touching it: a wall in a shade of the object's colour.
  std::optional<Rgb> panel;
  // A rectangle of the body's colour apart from the object: another thing of its colour.
  std::optional<cv::Rect> patch;
};

Scene MakeScene(const SceneSpec& s) {
  Scene out;
  cv::Mat img(480, 640, CV_8UC3, Bgr(kBackdrop));
  cv::RNG rng(s.clutter_seed);
  for (int i = 0; i < 60; ++i) {
    const cv::Scalar colour = Bgr(kClutter[rng.uniform(0, static_cast<int>(kClutter.size()))]);
    const cv::Point c(rng.uniform(0, 640), rng.uniform(0, 480));
    if (i % 2 == 0) {
      cv::circle(img, c, rng.uniform(10, 60), colour, cv::FILLED);
    } else {
      cv::rectangle(img, c, c + cv::Point(rng.uniform(20, 120), rng.uniform(20, 120)), colour,
                    cv::FILLED);
    }
  }
  // The bottle: a cap 50 x 40 over a neck and a 120 x 200 body with shoulders.
  const cv::Point a = s.at;
  const std::vector<cv::Point> body = {a + cv::Point(5, 40),   a + cv::Point(45, 40),
                                       a + cv::Point(45, 60),  a + cv::Point(85, 90),
                                       a + cv::Point(85, 290), a + cv::Point(-35, 290),
                                       a + cv::Point(-35, 90), a + cv::Point(5, 60)};
  out.body = cv::Mat::zeros(img.size(), CV_8UC1);
  cv::fillPoly(out.body, std::vector<std::vector<cv::Point>>{body}, 255);
  out.cap = cv::Mat::zeros(img.size(), CV_8UC1);
  cv::rectangle(out.cap, a, a + cv::Point(49, 39), 255, cv::FILLED);
  if (s.panel) {
    const cv::Rect box = cv::boundingRect(out.body);
    img(cv::Rect(box.br().x, box.y, img.cols - box.br().x, box.height)).setTo(Bgr(*s.panel));
  }
  if (s.patch) img(*s.patch).setTo(Bgr(s.body));
  img.setTo(Bgr(s.body), out.body);
  img.setTo(Bgr(s.cap), out.cap);
  out.object = out.body | out.cap;
  out.visible = out.object.clone();
  if (s.occluded > 0) {
    // A grey board slid in from the right until it covers `occluded` of the object.
    const double target = s.occluded * cv::countNonZero(out.object);
    cv::Rect box = cv::boundingRect(out.object);
    for (int x = box.br().x; x > box.x; --x) {
      const cv::Rect board(x, 0, img.cols - x, img.rows);
      if (cv::countNonZero(out.object(board)) >= target) {
        img(board).setTo(Bgr(kClutter[2]));
        out.visible(board).setTo(0);
        break;
      }
    }
  }
  img.convertTo(img, -1, s.gain, 0);
  cv::Mat noise(img.size(), CV_16SC3);
  cv::RNG noise_rng(s.clutter_seed + 100);
  noise_rng.fill(noise, cv::RNG::NORMAL, 0, kNoiseSigma);
  cv::Mat wide;
  img.convertTo(wide, CV_16SC3);
  cv::Mat(wide + noise).convertTo(out.bgr, CV_8UC3);  // saturating
  return out;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  const double u = cv::countNonZero(a | b);
  return u > 0 ? cv::countNonZero(a & b) / u : 0;
}

ColourDescriptor TrainedDescriptor() {
  const Scene train = MakeScene({});
  Result<ColourClustering> c = ColourClusterer({}).Cluster(train.bgr, train.object);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? c->descriptor : ColourDescriptor{};
}

TEST(ColourClustererTest, FindsBothColoursWithTheirMeansAndFractions) {
  const Scene scene = MakeScene({});
  const ColourClusterer clusterer({});
  const Result<ColourClustering> c = clusterer.Cluster(scene.bgr, scene.object);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  const ModelPalette& palette = clusterer.palette();
  ASSERT_EQ(c->descriptor.regions.size(), 2u);
  const ColourDescriptor::Region& body = c->descriptor.regions[0];
  const ColourDescriptor::Region& cap = c->descriptor.regions[1];
  EXPECT_EQ(body.palette_index, palette.Assign(kBody)) << palette.colour(body.palette_index).name;
  EXPECT_EQ(cap.palette_index, palette.Assign(kCap)) << palette.colour(cap.palette_index).name;
  EXPECT_NE(body.palette_index, cap.palette_index);
  // Means: the noise averages out (< 0.1 over thousands of pixels); the edge pixels the
  // median moves are of the same colour, so within 2 of the drawn colours.
  EXPECT_LT((body.mean - kBody).norm(), 2.0) << body.mean.transpose();
  EXPECT_LT((cap.mean - kCap).norm(), 2.0) << cap.mean.transpose();
  const double body_px = cv::countNonZero(scene.body), cap_px = cv::countNonZero(scene.cap);
  EXPECT_NEAR(body.area_fraction, body_px / (body_px + cap_px), 0.01);
  EXPECT_NEAR(cap.area_fraction, cap_px / (body_px + cap_px), 0.01);
  EXPECT_NEAR(body.area_fraction + cap.area_fraction, 1.0, 1e-12);
  EXPECT_GT(IoU(c->mask, scene.object), 0.97);
  EXPECT_EQ(c->palette_index.size(), scene.bgr.size());
}

TEST(ColourClustererTest, WithoutAMaskTheBorderRegionsAreBackground) {
  // A plain two-tone backdrop (a wall and a floor) runs off the picture.
  SceneSpec spec;
  Scene scene = MakeScene(spec);
  cv::Mat plain(scene.bgr.size(), CV_8UC3, Bgr(kBackdrop));
  plain.rowRange(330, 480).setTo(Bgr(kClutter[6]));
  scene.bgr.copyTo(plain, scene.object);
  const Result<ColourClustering> c = ColourClusterer({}).Cluster(plain);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->descriptor.regions.size(), 2u);
  EXPECT_LT((c->descriptor.regions[0].mean - kBody).norm(), 2.0);
  EXPECT_LT((c->descriptor.regions[1].mean - kCap).norm(), 2.0);
  EXPECT_GT(IoU(c->mask, scene.object), 0.97);
}

TEST(ColourClustererTest, KeepsOneColourWhenTheSecondIsSmall) {
  // The cap is ~7 % of the body: over min_region_fraction, under a ratio of 0.5.
  Scene scene = MakeScene({});
  ColourClusterer::Params params;
  params.second_region_min_ratio = 0.5;
  const Result<ColourClustering> c = ColourClusterer(params).Cluster(scene.bgr, scene.object);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->descriptor.regions.size(), 1u);
  EXPECT_DOUBLE_EQ(c->descriptor.regions[0].area_fraction, 1.0);
  EXPECT_GT(IoU(c->mask, scene.body), 0.97);
}

// A one-colour object whose top is lit and whose side is in shade falls into two model
// colours; they are shades of one colour, so the descriptor holds one region (without
// folding, a dimmer test light would label the whole object with the darker shade).
TEST(ColourClustererTest, FoldsTwoShadesOfOneColourIntoOne) {
  cv::Mat img(240, 320, CV_8UC3, Bgr(kBackdrop));
  const cv::Rect top(100, 60, 120, 60), side(100, 120, 120, 60);
  const Rgb lit(160, 105, 55), shaded = 0.5 * lit;
  img(top).setTo(Bgr(lit));
  img(side).setTo(Bgr(shaded));
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8UC1);
  mask(top | side).setTo(255);
  ColourClusterer::Params thesis;
  thesis.shade_merge_tolerance = 0;
  const Result<ColourClustering> two = ColourClusterer(thesis).Cluster(img, mask);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  ASSERT_EQ(two->descriptor.regions.size(), 2u);  // the palette splits the shades
  const Result<ColourClustering> one = ColourClusterer({}).Cluster(img, mask);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  ASSERT_EQ(one->descriptor.regions.size(), 1u);
  EXPECT_LT((one->descriptor.regions[0].mean - 0.75 * lit).norm(), 2.0);
  EXPECT_GT(IoU(one->mask, mask), 0.97);  // both shades' pixels stay in the mask
  // Two different hues are not folded.
  img(side).setTo(Bgr(Rgb(40, 60, 170)));
  const Result<ColourClustering> hues = ColourClusterer({}).Cluster(img, mask);
  ASSERT_TRUE(hues.ok());
  EXPECT_EQ(hues->descriptor.regions.size(), 2u);
}

// A table with a grey top and wooden legs (heldout_dev's colours as rendered): both
// paints fall into one model colour, whose mean is neither. The shading-line refit
// gives each paint its own region, and the segmenter, whose tolerance follows the
// noise, then finds the whole table in dimmer light; with the palette's mean it finds
// little of it.
TEST(ColourClustererTest, SplitsTwoPaintsThatShareAModelColour) {
  const Rgb grey(103, 103, 102), wood(164, 133, 84);
  ASSERT_EQ(ModelPalette::Default().Assign(grey), ModelPalette::Default().Assign(wood));
  auto draw = [&](double gain) {
    cv::Mat img(240, 320, CV_8UC3, Bgr(Rgb(60, 90, 140)));
    img(cv::Rect(60, 50, 200, 40)).setTo(Bgr(gain * grey));
    img(cv::Rect(70, 90, 30, 100)).setTo(Bgr(gain * wood));
    img(cv::Rect(220, 90, 30, 100)).setTo(Bgr(gain * wood));
    cv::Mat noise(img.size(), CV_16SC3), wide;
    cv::RNG rng(5);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1.5);
    img.convertTo(wide, CV_16SC3);
    cv::Mat(wide + noise).convertTo(img, CV_8UC3);
    return img;
  };
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8UC1);
  mask(cv::Rect(60, 50, 200, 40)).setTo(255);
  mask(cv::Rect(70, 90, 30, 100)).setTo(255);
  mask(cv::Rect(220, 90, 30, 100)).setTo(255);
  const cv::Mat train = draw(1.0);

  ColourClusterer::Params thesis;
  thesis.refit_shading_lines = false;
  const Result<ColourClustering> mixed = ColourClusterer(thesis).Cluster(train, mask);
  ASSERT_TRUE(mixed.ok()) << mixed.status().ToString();
  ASSERT_EQ(mixed->descriptor.regions.size(), 1u);

  const Result<ColourClustering> split = ColourClusterer({}).Cluster(train, mask);
  ASSERT_TRUE(split.ok()) << split.status().ToString();
  ASSERT_EQ(split->descriptor.regions.size(), 2u);
  EXPECT_LT((split->descriptor.regions[0].mean - grey).norm(), 2.0);  // 8000 px against 6000
  EXPECT_LT((split->descriptor.regions[1].mean - wood).norm(), 2.0);
  EXPECT_NEAR(split->descriptor.regions[0].area_fraction, 8000.0 / 14000, 0.01);
  EXPECT_GT(IoU(split->mask, mask), 0.99);

  const cv::Mat dim = draw(0.6);
  const ColourSegmenter segmenter({});
  const Result<ColourSegmentation> found = segmenter.Segment(dim, split->descriptor);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_GT(IoU(found->mask, mask), 0.95);
  const Result<ColourSegmentation> lost = segmenter.Segment(dim, mixed->descriptor);
  EXPECT_TRUE(!lost.ok() || IoU(lost->mask, mask) < 0.5);
}

TEST(ColourClustererTest, BadInputsAreInvalidArgument) {
  const Scene scene = MakeScene({});
  const ColourClusterer clusterer({});
  EXPECT_EQ(clusterer.Cluster(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  cv::Mat grey;
  cv::cvtColor(scene.bgr, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(clusterer.Cluster(grey).status().code(), StatusCode::kInvalidArgument);
  const Status size =
      clusterer.Cluster(scene.bgr, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))).status();
  EXPECT_EQ(size.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(size.message().find("mask"), std::string::npos) << size.message();
  cv::Mat float_mask;
  scene.object.convertTo(float_mask, CV_32F);
  EXPECT_EQ(clusterer.Cluster(scene.bgr, float_mask).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(clusterer.Cluster(scene.bgr, cv::Mat::zeros(scene.bgr.size(), CV_8UC1)).status().code(),
            StatusCode::kInvalidArgument);
  ColourClusterer::Params bad;
  bad.median_blur_px = 4;
  const Status s = ColourClusterer(bad).Cluster(scene.bgr).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("median_blur_px"), std::string::npos);
}

// The segmenter on a test scene with the object elsewhere among other clutter.
struct Found {
  Status status;
  double iou = 0;
  double similarity = 0;
  std::vector<double> fractions;  // of the found object, per descriptor region
};

Found SegmentTestScene(const ColourDescriptor& d, const SceneSpec& spec,
                       const ColourSegmenter::Params& params = {}) {
  const Scene scene = MakeScene(spec);
  const Result<ColourSegmentation> s = ColourSegmenter(params).Segment(scene.bgr, d);
  Found f;
  f.status = s.status();
  if (!s.ok()) return f;
  f.iou = IoU(s->mask, scene.visible);
  f.similarity = s->colour_similarity;
  // The figures, in the XML report (--gtest_output=xml).
  const std::string at = "gain" + std::to_string(spec.gain) + "_occluded" +
                         std::to_string(spec.occluded) + "_rule" +
                         std::to_string(static_cast<int>(params.rule));
  ::testing::Test::RecordProperty(at + "_iou", std::to_string(f.iou));
  ::testing::Test::RecordProperty(at + "_similarity", std::to_string(f.similarity));
  for (const ColourDescriptor::Region& r : s->found.regions) f.fractions.push_back(r.area_fraction);
  return f;
}

SceneSpec TestSpec() {
  SceneSpec spec;
  spec.at = {400, 120};
  spec.clutter_seed = 5;
  return spec;
}

TEST(ColourSegmenterTest, FindsTheObjectWithItsBoxAndBoundary) {
  const ColourDescriptor d = TrainedDescriptor();
  const Scene scene = MakeScene(TestSpec());
  const Result<ColourSegmentation> s = ColourSegmenter({}).Segment(scene.bgr, d);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_GT(IoU(s->mask, scene.object), 0.95);
  EXPECT_EQ(s->mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero((s->mask != 0) & (s->mask != 255)), 0);
  EXPECT_EQ(s->box, cv::boundingRect(s->mask));
  ASSERT_GT(s->boundary.size(), 100u);
  EXPECT_EQ(cv::boundingRect(s->boundary), s->box);
  for (size_t i = 0; i < s->boundary.size(); ++i) {
    const cv::Point p = s->boundary[i], q = s->boundary[(i + 1) % s->boundary.size()];
    ASSERT_EQ(s->mask.at<uint8_t>(p), 255);
    ASSERT_LE(std::max(std::abs(p.x - q.x), std::abs(p.y - q.y)), 1) << "every pixel, closed";
  }
  EXPECT_GT(s->colour_similarity, 0.95);
  ASSERT_EQ(s->found.regions.size(), 2u);
  EXPECT_LT((s->found.regions[0].mean - kBody).norm(), 3.0);
  EXPECT_LT((s->found.regions[1].mean - kCap).norm(), 3.0);
}

TEST(ColourSegmenterTest, SurvivesThirtyPercentBrighterAndDimmerLight) {
  // The gain segment 0.4x-1.6x holds 0.7x and 1.3x of the trained colours.
  const ColourDescriptor d = TrainedDescriptor();
  for (double gain : {0.7, 1.3}) {
    SceneSpec spec = TestSpec();
    spec.gain = gain;
    const Found f = SegmentTestScene(d, spec);
    ASSERT_TRUE(f.status.ok()) << gain << ": " << f.status.ToString();
    EXPECT_GT(f.iou, 0.9) << "gain " << gain;
    EXPECT_GT(f.similarity, 0.9) << "gain " << gain;
    ASSERT_EQ(f.fractions.size(), 2u);
    EXPECT_GT(f.fractions[1], 0.05) << "the cap, gain " << gain;
  }
}

// The thesis's darkest condition: 100 lux against training at 300 (a third of the
// colour) is still the object, while a dim colour of another hue close in absolute RGB
// is not taken for it: the tolerance shrinks with the light.
TEST(ColourSegmenterTest, FindsTheObjectAtAThirdOfTheLight) {
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.gain = 0.34;
  const Found f = SegmentTestScene(d, spec);
  ASSERT_TRUE(f.status.ok()) << f.status.ToString();
  EXPECT_GT(f.iou, 0.85);
  ColourSegmenter::Params fixed;
  fixed.tolerance_floor = 1;
  // A dim pixel 18 off the body's shade at a third of the light: within a fixed 30, not
  // within the scaled 10.
  const internal::ShadedRegion scaled =
      internal::MakeShadedRegion(kBody, 0.3, 1.6, ColourSegmenter::Params().tolerance_floor);
  const internal::ShadedRegion absolute = internal::MakeShadedRegion(kBody, 0.3, 1.6, 1);
  const Rgb dim = kBody / 3 + Rgb(18, 0, 0);  // off the (green) hue
  const float d_scaled = internal::SegmentDistance2(dim.z(), dim.y(), dim.x(), scaled);
  const float d_abs = internal::SegmentDistance2(dim.z(), dim.y(), dim.x(), absolute);
  EXPECT_LT(d_abs, 30 * 30);
  EXPECT_GT(d_scaled, 30 * 30);
}

TEST(ColourSegmenterTest, ThePaletteIndexRuleLosesColoursUnderOtherLight) {
  // The thesis's literal rule at the training light finds the object; 30 % dimmer the
  // cap (30, 50, 210) -> (21, 35, 147) turns navy and is lost, 30 % brighter the body
  // (30, 160, 40) -> (39, 208, 52) turns green and the object is not found.
  const ColourDescriptor d = TrainedDescriptor();
  ColourSegmenter::Params thesis;
  thesis.rule = ColourSegmenter::MatchRule::kPaletteIndex;
  EXPECT_GT(SegmentTestScene(d, TestSpec(), thesis).iou, 0.9);
  SceneSpec dim = TestSpec();
  dim.gain = 0.7;
  const Found dimmed = SegmentTestScene(d, dim, thesis);
  ASSERT_TRUE(dimmed.status.ok()) << dimmed.status.ToString();
  EXPECT_LT(dimmed.fractions[1], 0.01);
  EXPECT_LT(dimmed.iou, SegmentTestScene(d, dim).iou - 0.03);
  SceneSpec bright = TestSpec();
  bright.gain = 1.3;
  EXPECT_EQ(SegmentTestScene(d, bright, thesis).status.code(), StatusCode::kNotFound);
}

TEST(ColourSegmenterTest, SurvivesTwentyPercentOcclusion) {
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.occluded = 0.2;
  const Found f = SegmentTestScene(d, spec);
  ASSERT_TRUE(f.status.ok()) << f.status.ToString();
  EXPECT_GT(f.iou, 0.9);  // against the visible part
  EXPECT_GT(f.similarity, 0.9);
}

TEST(ColourSegmenterTest, SimilarityFallsForAnotherColour) {
  // The body painted a bluer green (30, 160, 60): 19.4 from the trained colour's gain
  // segment. At a fixed tolerance of 30 (a noisy camera's) still found, but scored
  // exp(-19.4^2 / 800) = 0.62 on the body and 1 on the cap: ~0.67 overall (the body is
  // 93 % of the area).
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.body = Rgb(30, 160, 60);
  ColourSegmenter::Params fixed;
  fixed.noise_tolerance_factor = 0;
  const Found f = SegmentTestScene(d, spec, fixed);
  ASSERT_TRUE(f.status.ok()) << f.status.ToString();
  EXPECT_GT(f.iou, 0.9);
  EXPECT_GT(f.similarity, 0.55);
  EXPECT_LT(f.similarity, 0.75);
  // At the tolerance this image's noise sets, 19.4 is another colour: the body is not
  // the trained object (only the cap, or nothing, matches).
  const Found adaptive = SegmentTestScene(d, spec);
  EXPECT_LT(adaptive.iou, 0.5);
}

// Describe() gives a region the colours of its own pixels: the object is found joined to a
// panel in a shade of its body colour (18 off its shading line, within the tolerance this
// image's noise sets), whose pixels pull the found body colour off; the object's own
// mask, as a cut by depth would give it, has the object's colours again.
TEST(ColourSegmenterTest, DescribeGivesARegionTheColoursOfItsOwnPixels) {
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.panel = kBody + Rgb(0, 0, 18);
  const Scene scene = MakeScene(spec);
  const ColourSegmenter segmenter((ColourSegmenter::Params()));
  const Result<ColourSegmentation> joined = segmenter.Segment(scene.bgr, d);
  ASSERT_TRUE(joined.ok()) << joined.status().ToString();
  ASSERT_GT(cv::countNonZero(joined->mask), 1.5 * cv::countNonZero(scene.object));
  EXPECT_LT(joined->colour_similarity, 0.85);

  // The same region described again: the same colours.
  const Result<ColourSegmentation> again = segmenter.Describe(scene.bgr, joined->mask, d);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_NEAR(again->colour_similarity, joined->colour_similarity, 1e-9);
  ASSERT_EQ(again->found.regions.size(), 2u);
  for (int r = 0; r < 2; ++r) {
    EXPECT_LT((again->found.regions[r].mean - joined->found.regions[r].mean).norm(), 1e-9);
    EXPECT_NEAR(again->found.regions[r].area_fraction, joined->found.regions[r].area_fraction,
                1e-9);
  }
  EXPECT_EQ(again->box, joined->box);

  // The object alone.
  const Result<ColourSegmentation> object = segmenter.Describe(scene.bgr, scene.object, d);
  ASSERT_TRUE(object.ok()) << object.status().ToString();
  EXPECT_GT(object->colour_similarity, 0.95);
  EXPECT_LT((object->found.regions[0].mean - kBody).norm(), 3.0);
  EXPECT_EQ(object->box, cv::boundingRect(scene.object));

  // An empty region has no colours; a mask of another size is refused by name.
  const Result<ColourSegmentation> empty =
      segmenter.Describe(scene.bgr, cv::Mat::zeros(scene.bgr.size(), CV_8UC1), d);
  ASSERT_TRUE(empty.ok()) << empty.status().ToString();
  EXPECT_EQ(empty->colour_similarity, 0);
  const Result<ColourSegmentation> bad =
      segmenter.Describe(scene.bgr, cv::Mat::zeros(10, 10, CV_8UC1), d);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("mask"), std::string::npos);
}

// A larger thing of the body's colour is the best region; the object comes next, described
// as Segment() would describe it alone.
TEST(ColourSegmenterTest, SegmentRegionsRanksTheRegionsBestFirst) {
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.patch = cv::Rect(20, 100, 200, 330);
  const Scene scene = MakeScene(spec);
  cv::Mat patch = cv::Mat::zeros(scene.bgr.size(), CV_8UC1);
  patch(*spec.patch).setTo(255);
  const ColourSegmenter segmenter((ColourSegmenter::Params()));
  const Result<std::vector<ColourSegmentation>> regions = segmenter.SegmentRegions(scene.bgr, d, 3);
  ASSERT_TRUE(regions.ok()) << regions.status().ToString();
  ASSERT_GE(regions->size(), 2u);
  EXPECT_LE(regions->size(), 3u);
  EXPECT_GT(IoU((*regions)[0].mask, patch), 0.9);
  EXPECT_GT(IoU((*regions)[1].mask, scene.object), 0.95);
  EXPECT_GT((*regions)[1].colour_similarity, 0.95);
  EXPECT_EQ((*regions)[1].box, cv::boundingRect((*regions)[1].mask));
  EXPECT_EQ(cv::boundingRect((*regions)[1].boundary), (*regions)[1].box);

  // Segment() is the first of them.
  const Result<ColourSegmentation> best = segmenter.Segment(scene.bgr, d);
  ASSERT_TRUE(best.ok()) << best.status().ToString();
  EXPECT_EQ(cv::countNonZero(best->mask != (*regions)[0].mask), 0);
  EXPECT_EQ(best->colour_similarity, (*regions)[0].colour_similarity);
  // One region asked for: the best alone.
  const Result<std::vector<ColourSegmentation>> one = segmenter.SegmentRegions(scene.bgr, d, 1);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  EXPECT_EQ(one->size(), 1u);

  const Result<std::vector<ColourSegmentation>> none = segmenter.SegmentRegions(scene.bgr, d, 0);
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("max_regions"), std::string::npos);
}

TEST(ColourSegmenterTest, ASmoothedImageGivenOnceSegmentsAsTheImageAlone) {
  const ColourDescriptor d = TrainedDescriptor();
  SceneSpec spec = TestSpec();
  spec.patch = cv::Rect(20, 100, 200, 330);
  const Scene scene = MakeScene(spec);
  const ColourSegmenter segmenter((ColourSegmenter::Params()));
  const cv::Mat smoothed = segmenter.Smoothed(scene.bgr);
  // Smoothing changed the noisy image, so the equality below is not trivial.
  EXPECT_GT(cv::norm(smoothed, scene.bgr, cv::NORM_L1), 0);
  const Result<std::vector<ColourSegmentation>> alone = segmenter.SegmentRegions(scene.bgr, d, 3);
  const Result<std::vector<ColourSegmentation>> given =
      segmenter.SegmentRegions(scene.bgr, smoothed, d, 3);
  ASSERT_TRUE(alone.ok()) << alone.status().ToString();
  ASSERT_TRUE(given.ok()) << given.status().ToString();
  ASSERT_EQ(given->size(), alone->size());
  for (size_t i = 0; i < alone->size(); ++i) {
    EXPECT_EQ(cv::countNonZero((*given)[i].mask != (*alone)[i].mask), 0) << i;
    EXPECT_EQ((*given)[i].colour_similarity, (*alone)[i].colour_similarity) << i;
  }
  // A smoothed image of another image's size is refused, named.
  const Result<std::vector<ColourSegmentation>> wrong =
      segmenter.SegmentRegions(scene.bgr, smoothed(cv::Rect(0, 0, 100, 100)), d, 3);
  EXPECT_EQ(wrong.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(wrong.status().message().find("smoothed"), std::string::npos);
}

TEST(ColourSegmenterTest, ToleranceFollowsTheImageNoise) {
  const ColourSegmenter segmenter((ColourSegmenter::Params()));
  EXPECT_DOUBLE_EQ(segmenter.Tolerance(0.5), 6.0);    // the floor
  EXPECT_DOUBLE_EQ(segmenter.Tolerance(4.0), 14.0);   // 3.5 sigma
  EXPECT_DOUBLE_EQ(segmenter.Tolerance(20.0), 30.0);  // the cap
  ColourSegmenter::Params fixed;
  fixed.noise_tolerance_factor = 0;
  EXPECT_DOUBLE_EQ(ColourSegmenter(fixed).Tolerance(0.5), 30.0);
  ColourSegmenter::Params bad;
  bad.min_colour_tolerance = 40;
  EXPECT_NE(bad.Validate().message().find("min_colour_tolerance"), std::string::npos);
}

TEST(ImageNoiseTest, EstimatesTheNoiseOfAFlatImageAndIgnoresTexture) {
  cv::Mat flat(240, 320, CV_8UC3, cv::Scalar(100, 120, 140));
  cv::Mat noise(flat.size(), CV_16SC3);
  cv::theRNG().state = 7;
  cv::randn(noise, 0, 4.0);
  cv::Mat noisy;
  flat.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(noisy, CV_8UC3);
  Result<double> sigma = EstimateImageNoise(noisy);
  ASSERT_TRUE(sigma.ok());
  // The smoothest tenth of the blocks: a little below the true 4.
  EXPECT_GT(*sigma, 3.0);
  EXPECT_LT(*sigma, 4.5);
  // A strongly textured left half does not move it: the right half is still smooth.
  cv::Mat textured = noisy.clone();
  cv::Mat texture(240, 160, CV_8UC3);
  cv::randu(texture, 0, 255);
  texture.copyTo(textured(cv::Rect(0, 0, 160, 240)));
  Result<double> with_texture = EstimateImageNoise(textured);
  ASSERT_TRUE(with_texture.ok());
  EXPECT_NEAR(*with_texture, *sigma, 0.5);
  EXPECT_EQ(EstimateImageNoise(cv::Mat(4, 4, CV_8UC3)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(EstimateImageNoise(cv::Mat(20, 20, CV_8UC1)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ColourSegmenterTest, NotFoundWhenTheColourIsAbsent) {
  ColourDescriptor magenta;
  magenta.regions.push_back(
      {Rgb(230, 20, 230), ModelPalette::Default().Assign(Rgb(230, 20, 230)), 1});
  const Found f = SegmentTestScene(magenta, TestSpec());
  EXPECT_EQ(f.status.code(), StatusCode::kNotFound);
  EXPECT_NE(f.status.message().find("no region"), std::string::npos) << f.status.message();
}

TEST(ColourSegmenterTest, BadInputsAreInvalidArgument) {
  const ColourDescriptor d = TrainedDescriptor();
  const Scene scene = MakeScene(TestSpec());
  const ColourSegmenter seg({});
  EXPECT_EQ(seg.Segment(cv::Mat(), d).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(seg.Segment(cv::Mat(48, 64, CV_8UC1, cv::Scalar(0)), d).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(seg.Segment(cv::Mat(48, 64, CV_16UC3), d).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(seg.Segment(scene.bgr, ColourDescriptor{}).status().code(),
            StatusCode::kInvalidArgument);
  ColourDescriptor three = d;
  three.regions.push_back(d.regions[0]);
  three.regions.push_back(d.regions[0]);
  EXPECT_EQ(seg.Segment(scene.bgr, three).status().code(), StatusCode::kInvalidArgument);
  ColourDescriptor nan = d;
  nan.regions[0].mean.x() = std::nan("");
  const Status n = seg.Segment(scene.bgr, nan).status();
  EXPECT_EQ(n.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(n.message().find("regions[0].mean"), std::string::npos) << n.message();
  ColourDescriptor index = d;
  index.regions[1].palette_index = 30;
  EXPECT_EQ(seg.Segment(scene.bgr, index).status().code(), StatusCode::kInvalidArgument);
  ColourSegmenter::Params bad;
  bad.gain_min = 0;
  const Status s = ColourSegmenter(bad).Segment(scene.bgr, d).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("gain_min"), std::string::npos);
  bad = {};
  bad.colour_tolerance = std::nan("");
  EXPECT_EQ(ColourSegmenter(bad).Segment(scene.bgr, d).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
