// Floor labelling (Stiene 2006 sec. 2) of synthetic AIS 3DLS scans: 361 x 500 (its
// middle resolution, the figure to watch) and the other resolutions of sec. 1.2; then
// Scan::Validate() alone (part of Label()'s contract) and the cost of making a scan.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>

#include "silhouette/floor/floor_labeller.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {
namespace {

// Demo scene 0 (a room, a person, distractors) with 1 cm range noise.
Scan DemoScan(int points_per_line, int lines) {
  const DemoScene demo = MakeDemoScene(0, 2006);
  SyntheticScanner::Params p;
  p.points_per_line = points_per_line;
  p.lines = lines;
  Result<SyntheticScan> s = SyntheticScanner(p).Capture(demo.scene, demo.scanner_pose, 1);
  if (!s.ok()) {
    std::cerr << s.status().ToString() << "\n";
    std::abort();
  }
  return std::move(s->scan);
}

void BM_FloorLabel(benchmark::State& state) {
  const Scan scan = DemoScan(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const FloorLabeller labeller(FloorLabeller::Params{});
  for (auto _ : state) {
    Result<LabelGrid> labels = labeller.Label(scan);
    benchmark::DoNotOptimize(labels);
  }
  state.SetItemsProcessed(state.iterations() * scan.size());
}
BENCHMARK(BM_FloorLabel)
    ->Args({361, 500})
    ->Args({181, 250})
    ->Args({721, 500})
    ->Unit(benchmark::kMicrosecond);

void BM_ScanValidate361x500(benchmark::State& state) {
  const Scan scan = DemoScan(361, 500);
  for (auto _ : state) {
    Status st = scan.Validate();
    benchmark::DoNotOptimize(st);
  }
}
BENCHMARK(BM_ScanValidate361x500)->Unit(benchmark::kMicrosecond);

void BM_SyntheticCapture361x500(benchmark::State& state) {
  const DemoScene demo = MakeDemoScene(0, 2006);
  const SyntheticScanner scanner(SyntheticScanner::Params{});
  uint64_t seed = 0;
  for (auto _ : state) {
    Result<SyntheticScan> s = scanner.Capture(demo.scene, demo.scanner_pose, ++seed);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_SyntheticCapture361x500)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
