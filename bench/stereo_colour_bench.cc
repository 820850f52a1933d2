// The colour stage of the stereo pipeline (Byeon 2010 sec. 3.1) at 640x480 on one core:
// model-colour assignment (ModelPalette::AssignImage, per lookup-table size), test-side
// segmentation by a stored descriptor (ColourSegmenter, both match rules) and training
// (ColourClusterer). A recognition runs the segmenter on both images of a pair, inside
// the pair's 20 ms budget.
// Images: "aloe", the OpenCV sample's left view (Middlebury aloe, natural colours)
// resized to 640x480; "scene", a drawn two-colour bottle among 60 clutter shapes with
// noise (sigma 6), as tests/stereo/colour_test.cc; "random", uniform colours (worst
// case for the table: no coherence, every cell visited).
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "silhouette/stereo/colour/colour_clusterer.h"
#include "silhouette/stereo/colour/colour_segmenter.h"
#include "silhouette/stereo/colour/model_palette.h"

namespace silhouette {
namespace {

const cv::Size kVga(640, 480);

cv::Mat Aloe() {
  const cv::Mat image =
      cv::imread(std::string(SILHOUETTE_SHARED_DATA) + "/opencv_samples_stereo/aloeL.jpg");
  if (image.empty()) return image;
  cv::Mat out;
  cv::resize(image, out, kVga, 0, 0, cv::INTER_AREA);
  return out;
}

struct Scene {
  cv::Mat bgr, object;
};

Scene DrawnScene() {
  Scene s;
  cv::Mat img(kVga, CV_8UC3, cv::Scalar(170, 190, 200));
  const std::vector<cv::Scalar> clutter = {{40, 40, 200},   {50, 200, 220}, {128, 128, 128},
                                           {230, 230, 230}, {160, 30, 100}, {30, 130, 230},
                                           {30, 60, 90},    {210, 200, 60}, {50, 50, 50}};
  cv::RNG rng(3);
  for (int i = 0; i < 60; ++i) {
    const cv::Point c(rng.uniform(0, kVga.width), rng.uniform(0, kVga.height));
    const cv::Scalar colour = clutter[rng.uniform(0, static_cast<int>(clutter.size()))];
    if (i % 2)
      cv::circle(img, c, rng.uniform(10, 60), colour, cv::FILLED);
    else
      cv::rectangle(img, c, c + cv::Point(rng.uniform(20, 120), rng.uniform(20, 120)), colour,
                    cv::FILLED);
  }
  s.object = cv::Mat::zeros(kVga, CV_8UC1);
  cv::rectangle(s.object, cv::Rect(260, 140, 120, 200), 255, cv::FILLED);
  img.setTo(cv::Scalar(40, 160, 30), s.object);
  cv::Mat cap = cv::Mat::zeros(kVga, CV_8UC1);
  cv::rectangle(cap, cv::Rect(295, 100, 50, 40), 255, cv::FILLED);
  img.setTo(cv::Scalar(210, 50, 30), cap);
  s.object |= cap;
  cv::Mat noise(kVga, CV_16SC3), wide;
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  img.convertTo(wide, CV_16SC3);
  cv::Mat(wide + noise).convertTo(s.bgr, CV_8UC3);
  return s;
}

cv::Mat RandomColours() {
  cv::Mat img(kVga, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

// Range(0): image (0 aloe, 1 scene, 2 random); range(1): lut_bits.
cv::Mat ImageFor(benchmark::State& state) {
  switch (state.range(0)) {
    case 0:
      return Aloe();
    case 1:
      return DrawnScene().bgr;
    default:
      return RandomColours();
  }
}

void BM_PaletteAssignImage(benchmark::State& state) {
  const cv::Mat image = ImageFor(state);
  if (image.empty()) {
    state.SkipWithError("shared data missing: opencv_samples_stereo/aloeL.jpg");
    return;
  }
  ModelPalette::Params params;
  params.lut_bits = static_cast<int>(state.range(1));
  const ModelPalette palette = *ModelPalette::Create(ThesisModelColours(), params);
  for (auto _ : state) {
    Result<cv::Mat> index = palette.AssignImage(image);
    benchmark::DoNotOptimize(index);
  }
  state.counters["fallback_cells"] = palette.FallbackCellFraction();
  state.SetItemsProcessed(state.iterations() * image.total());
}
BENCHMARK(BM_PaletteAssignImage)
    ->ArgsProduct({{0, 1, 2}, {5, 6, 7}})
    ->ArgNames({"image", "lut_bits"})
    ->Unit(benchmark::kMillisecond);

void BM_PaletteBuild(benchmark::State& state) {
  ModelPalette::Params params;
  params.lut_bits = static_cast<int>(state.range(0));
  for (auto _ : state) {
    Result<ModelPalette> p = ModelPalette::Create(ThesisModelColours(), params);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_PaletteBuild)->Arg(5)->Arg(6)->Arg(7)->Unit(benchmark::kMillisecond);

// Segmenting the drawn scene by the bottle's descriptor (trained on the same scene) and
// the aloe by a descriptor of its central region (its plant and pot).
void BM_ColourSegment(benchmark::State& state) {
  cv::Mat image, mask;
  if (state.range(0) == 0) {
    image = Aloe();
    if (image.empty()) {
      state.SkipWithError("shared data missing: opencv_samples_stereo/aloeL.jpg");
      return;
    }
    mask = cv::Mat::zeros(kVga, CV_8UC1);
    cv::rectangle(mask, cv::Rect(220, 140, 200, 200), 255, cv::FILLED);
  } else {
    const Scene s = DrawnScene();
    image = s.bgr;
    mask = s.object;
  }
  const Result<ColourClustering> trained = ColourClusterer({}).Cluster(image, mask);
  if (!trained.ok()) {
    state.SkipWithError(trained.status().ToString().c_str());
    return;
  }
  ColourSegmenter::Params params;
  params.rule = static_cast<ColourSegmenter::MatchRule>(state.range(1));
  // The photograph at the largest tolerance (a noisy camera's): most of its textured
  // image then matches, the segmenter's worst case. At the tolerance its own noise sets,
  // no 0.1 % of it joins up under the box's colours.
  if (state.range(0) == 0) params.noise_tolerance_factor = 0;
  const ColourSegmenter segmenter(params);
  double object_px = 0;
  for (auto _ : state) {
    Result<ColourSegmentation> s = segmenter.Segment(image, trained->descriptor);
    if (!s.ok()) {
      state.SkipWithError(s.status().ToString().c_str());
      return;
    }
    object_px = cv::countNonZero(s->mask);
    benchmark::DoNotOptimize(s);
  }
  state.counters["object_px"] = object_px;
}
BENCHMARK(BM_ColourSegment)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"image", "rule"})
    ->Unit(benchmark::kMillisecond);

void BM_ColourCluster(benchmark::State& state) {
  const Scene s = DrawnScene();
  const ColourClusterer clusterer({});
  for (auto _ : state) {
    Result<ColourClustering> c =
        state.range(0) ? clusterer.Cluster(s.bgr, s.object) : clusterer.Cluster(s.bgr);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_ColourCluster)->Arg(1)->Arg(0)->ArgName("masked")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
