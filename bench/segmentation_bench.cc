// Stage-by-stage cost of the contour extraction cascade (Stiene 2006 Fig. 2) on a
// 361 x 500 scan, the 3DLS's finest mode (sec. 1.2): a 10 m x 8 m room seen by the
// synthetic scanner, with a person 3 m ahead and a box to the left. The paper reports
// 479 ms for this cascade; our target is <= 5 ms on one thread. BM_Splitting and
// BM_ContoursOfParts are the depth split and the contours of its parts, which replace
// BM_Contours when Segmenter::Params::split is enabled.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "silhouette/detect/segmenter.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

SyntheticScene RoomScene() {
  SyntheticScene scene;
  SceneWalls walls;
  walls.center = Eigen::Vector2d(3.0, 0.0);
  walls.size_m = Eigen::Vector2d(10.0, 8.0);
  scene.walls = walls;
  // A person standing 3 m ahead: legs, torso, arms close to it, head.
  SceneObject person;
  person.class_name = "person";
  const Eigen::Vector3d p(3.0, 0.3, 0.0);
  const auto at = [&p](double y, double z) {
    return Eigen::Vector3d(p + Eigen::Vector3d(0, y, z));
  };
  person.parts.push_back(Capsule{at(0.09, 0.08), at(0.09, 0.9), 0.08});
  person.parts.push_back(Capsule{at(-0.09, 0.08), at(-0.09, 0.9), 0.08});
  person.parts.push_back(VerticalCylinder{at(0, 0.85), 0.18, 0.6});
  person.parts.push_back(Capsule{at(0.22, 1.4), at(0.23, 0.85), 0.05});
  person.parts.push_back(Capsule{at(-0.22, 1.4), at(-0.23, 0.85), 0.05});
  person.parts.push_back(Sphere{at(0, 1.6), 0.11});
  scene.objects.push_back(person);
  SceneObject box;
  box.class_name = "box";
  OrientedBox b;
  b.center = Eigen::Vector3d(4.0, 2.0, 0.3);
  b.half_extents_m = Eigen::Vector3d(0.3, 0.4, 0.3);
  b.orientation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  box.parts.push_back(b);
  scene.objects.push_back(box);
  return scene;
}

// The depth split switched on (it is off by default).
DepthSplitter::Params Split() {
  DepthSplitter::Params p;
  p.enabled = true;
  return p;
}

// One scan shared by all benchmarks, with the labels and intermediate images that the
// per-stage benchmarks start from.
struct Fixture {
  Scan scan;
  Segmenter segmenter{Segmenter::Params{}};
  LabelGrid labels;
  RangeImage image;
  cv::Mat1b thresholded, opened;
  RegionParts parts;

  Fixture() {
    SyntheticScanner::Params sp;  // 361 x 500 over 180 x 120 deg
    const SyntheticScene scene = RoomScene();
    Result<SyntheticScan> s = SyntheticScanner(sp).Capture(
        scene, ScannerPoseOnFloor(scene.floor, {0, 0}, 0.5, Angle()), 1);
    Check(s.status());
    scan = s->scan;
    Result<LabelGrid> l = segmenter.Label(scan);
    Check(l.status());
    labels = *l;
    Result<RangeImage> i = RangeImageRenderer(segmenter.params().render).Render(scan, labels);
    Check(i.status());
    image = *i;
    const Binariser binariser(segmenter.params().binarise);
    thresholded = *binariser.Threshold(image);
    opened = *binariser.Open(thresholded);
    parts = *DepthSplitter(Split()).Split(image, opened);
    const ContourExtractor extractor(segmenter.params().contours);
    std::printf("scan %d x %d, image %d x %d, %zu contours (%zu after the depth split, %d parts)\n",
                scan.width, scan.height, image.gray.cols, image.gray.rows,
                extractor.Extract(opened)->size(), extractor.ExtractParts(parts)->size(),
                parts.count);
  }
  static void Check(const Status& s) {
    if (s.ok()) return;
    std::fprintf(stderr, "fixture: %s\n", s.ToString().c_str());
    std::exit(1);
  }
};

const Fixture& Get() {
  static const Fixture* f = new Fixture();
  return *f;
}

void BM_Labelling(benchmark::State& state) {
  const Fixture& f = Get();
  for (auto _ : state) benchmark::DoNotOptimize(f.segmenter.Label(f.scan));
}
BENCHMARK(BM_Labelling)->Unit(benchmark::kMillisecond);

void BM_Rendering(benchmark::State& state) {
  const Fixture& f = Get();
  const RangeImageRenderer renderer(f.segmenter.params().render);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(f.scan, f.labels));
}
BENCHMARK(BM_Rendering)->Unit(benchmark::kMillisecond);

void BM_RenderingVirtualView(benchmark::State& state) {
  const Fixture& f = Get();
  const RangeImageRenderer renderer(f.segmenter.params().render);
  const Eigen::Isometry3d view = DefaultTrainingViews()[1];
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(f.scan, f.labels, view));
}
BENCHMARK(BM_RenderingVirtualView)->Unit(benchmark::kMillisecond);

void BM_Binarisation(benchmark::State& state) {
  const Fixture& f = Get();
  const Binariser binariser(f.segmenter.params().binarise);
  for (auto _ : state) benchmark::DoNotOptimize(binariser.Threshold(f.image));
}
BENCHMARK(BM_Binarisation)->Unit(benchmark::kMillisecond);

void BM_Opening(benchmark::State& state) {
  const Fixture& f = Get();
  const Binariser binariser(f.segmenter.params().binarise);
  for (auto _ : state) benchmark::DoNotOptimize(binariser.Open(f.thresholded));
}
BENCHMARK(BM_Opening)->Unit(benchmark::kMillisecond);

void BM_Contours(benchmark::State& state) {
  const Fixture& f = Get();
  const ContourExtractor extractor(f.segmenter.params().contours);
  for (auto _ : state) benchmark::DoNotOptimize(extractor.Extract(f.opened));
}
BENCHMARK(BM_Contours)->Unit(benchmark::kMillisecond);

void BM_Splitting(benchmark::State& state) {
  const Fixture& f = Get();
  const DepthSplitter splitter(Split());
  for (auto _ : state) benchmark::DoNotOptimize(splitter.Split(f.image, f.opened));
}
BENCHMARK(BM_Splitting)->Unit(benchmark::kMillisecond);

void BM_ContoursOfParts(benchmark::State& state) {
  const Fixture& f = Get();
  const ContourExtractor extractor(f.segmenter.params().contours);
  for (auto _ : state) benchmark::DoNotOptimize(extractor.ExtractParts(f.parts));
}
BENCHMARK(BM_ContoursOfParts)->Unit(benchmark::kMillisecond);

// Labelling + rendering + binarisation + opening + contours, as the detector runs them
// (with the depth split when its range(0) is 1: + splitting).
void BM_Cascade(benchmark::State& state) {
  const Fixture& f = Get();
  Segmenter::Params params = f.segmenter.params();
  params.split.enabled = state.range(0) == 1;
  const Segmenter segmenter(params);
  StageTimes times;
  for (auto _ : state) {
    Result<LabelGrid> labels = segmenter.Label(f.scan, &times);
    benchmark::DoNotOptimize(
        segmenter.SegmentView(f.scan, *labels, Eigen::Isometry3d::Identity(), &times));
  }
  for (const auto& [stage, ms] : times.ms) {
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  }
}
BENCHMARK(BM_Cascade)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
