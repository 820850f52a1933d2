// Curve features (Byeon 2010 sec. 3.2) per boundary of an object in a 640 x 480 image. The
// recognition of one pair has 20 ms on one core and runs this on both images: target
// < 1 ms per boundary. The objects are drawn with fillPoly / ellipse and traced with
// findContours (CHAIN_APPROX_NONE) as the pipeline's masks are:
//   Object: a kettle-like outline (an elliptic body, a spout, a handle, a lid; corners
//     and curves), ~1500 boundary points.
//   Star: a 24-armed star, many corners and candidates (the window test's worst case).
//   Circle: no feature passes min_cost (the cheap path).
// "Raw" runs the thesis's form (no smoothing, no arc-length resampling) on the Object.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "silhouette/stereo/curves/curve_feature_detector.h"

namespace silhouette {
namespace {

// The outer boundary of the mask's one blob (empty if it has several).
std::vector<cv::Point> Outer(const cv::Mat1b& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  return contours.size() == 1 ? contours[0] : std::vector<cv::Point>{};
}

cv::Mat1b ObjectMask() {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  const cv::Scalar on(255);
  cv::ellipse(mask, {320, 290}, {190, 140}, 0, 0, 360, on, cv::FILLED);  // body
  const std::vector<cv::Point> spout = {{470, 270}, {600, 130}, {615, 145}, {490, 320}};
  const std::vector<cv::Point> lid = {{240, 170}, {400, 170}, {375, 110}, {265, 110}};
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{spout, lid}, on);
  cv::ellipse(mask, {140, 270}, {75, 90}, 0, 0, 360, on, 25, cv::LINE_8);  // handle
  return mask;
}

cv::Mat1b StarMask() {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  std::vector<cv::Point> star;
  for (int k = 0; k < 48; ++k) {
    const double t = std::numbers::pi * k / 24, r = k % 2 == 0 ? 200 : 150;
    star.emplace_back(static_cast<int>(320 + r * std::cos(t)),
                      static_cast<int>(240 + r * std::sin(t)));
  }
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{star}, cv::Scalar(255));
  return mask;
}

cv::Mat1b CircleMask() {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::circle(mask, {320, 240}, 210, cv::Scalar(255), cv::FILLED);
  return mask;
}

void Run(benchmark::State& state, const cv::Mat1b& mask, const CurveFeatureDetector::Params& p) {
  const std::vector<cv::Point> boundary = Outer(mask);
  const CurveFeatureDetector detector(p);
  Result<std::vector<CurveFeature>> first = detector.Detect(boundary);
  if (!first.ok()) {
    state.SkipWithError(first.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    Result<std::vector<CurveFeature>> f = detector.Detect(boundary);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["points"] = static_cast<double>(boundary.size());
  state.counters["features"] = static_cast<double>(first->size());
}

CurveFeatureDetector::Params Raw() {
  CurveFeatureDetector::Params p;
  p.smoothing_sigma_points = 0;
  p.resample_by_arc_length = false;
  return p;
}

void BM_CurvesObject(benchmark::State& s) { Run(s, ObjectMask(), {}); }
void BM_CurvesStar(benchmark::State& s) { Run(s, StarMask(), {}); }
void BM_CurvesCircle(benchmark::State& s) { Run(s, CircleMask(), {}); }
void BM_CurvesObjectRaw(benchmark::State& s) { Run(s, ObjectMask(), Raw()); }
BENCHMARK(BM_CurvesObject)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CurvesStar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CurvesCircle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CurvesObjectRaw)->Unit(benchmark::kMicrosecond);

// The boundary itself (findContours on the 640 x 480 mask), for scale: another stage's.
void BM_FindContoursObject(benchmark::State& state) {
  const cv::Mat1b mask = ObjectMask();
  for (auto _ : state) benchmark::DoNotOptimize(Outer(mask));
}
BENCHMARK(BM_FindContoursObject)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
