// Floor labelling (Stiene 2006 sec. 2) of synthetic AIS 3DLS scans: 361 x 500 (its
// middle resolution, the figure to watch) and the other resolutions of sec. 1.2; then
// Scan::Validate() alone (part of Label()'s contract) and the cost of making a scan.
// Then the real SemanticKITTI scan from its raw points: the whole path
// (CloudFloorLabeller: organizing, labelling, a label per point; the figure to watch,
// target < 5 ms on one core) and its two stages apart, each with the paper's Params and
// with FloorLabeller::Params::KittiHdl64(). Then organizing a real Argoverse 2 sweep by
// its beam ids (RingOrganizer) and, for comparison, without them.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "silhouette/floor/cloud_floor_labeller.h"
#include "silhouette/floor/floor_labeller.h"
#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/scan/ring_organizer.h"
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

// The x, y, z of lidar_semantickitti_sample/000000.bin (float32 x, y, z, remission).
const std::vector<Eigen::Vector3f>& KittiPoints() {
  static const std::vector<Eigen::Vector3f> points = [] {
    const std::string path =
        std::string(SILHOUETTE_SHARED_DATA) + "/lidar_semantickitti_sample/000000.bin";
    Result<std::vector<Eigen::Vector3f>> p = ReadKittiBinPoints(path);
    if (!p.ok()) {
      std::cerr << p.status().ToString() << "\n";
      std::abort();
    }
    return std::move(p).value();
  }();
  return points;
}

FloorLabeller::Params KittiLabellerParams(int64_t preset) {
  return preset ? FloorLabeller::Params::KittiHdl64() : FloorLabeller::Params{};
}

// Raw points to one label per point. Arg: 0 the paper's Params, 1 KittiHdl64().
void BM_KittiRawPointsToLabels(benchmark::State& state) {
  const std::vector<Eigen::Vector3f>& points = KittiPoints();
  CloudFloorLabeller::Params p;
  p.labeller = KittiLabellerParams(state.range(0));
  const CloudFloorLabeller labeller(p);
  for (auto _ : state) {
    Result<std::vector<PointLabel>> labels = labeller.Label(points);
    benchmark::DoNotOptimize(labels);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
}
BENCHMARK(BM_KittiRawPointsToLabels)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The first stage alone: the ScanOrganizer's grid (2009 x 64).
void BM_KittiOrganize(benchmark::State& state) {
  const std::vector<Eigen::Vector3f>& points = KittiPoints();
  const ScanOrganizer organizer(ScanOrganizer::Params{});
  std::vector<int> cell_of_point;
  for (auto _ : state) {
    Result<Scan> scan = organizer.Organize(points, &cell_of_point);
    benchmark::DoNotOptimize(scan);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
}
BENCHMARK(BM_KittiOrganize)->Unit(benchmark::kMillisecond);

// The Argoverse 2 sweep (lidar_argoverse2_sample: two stacked 32-beam units) and its
// beam ids: RingOrganizer's grid (64 rings), and ScanOrganizer's on the same points.
struct RingSweep {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
};
const RingSweep& ArgoverseSweep() {
  static const RingSweep sweep = [] {
    const std::string path =
        std::string(SILHOUETTE_SHARED_DATA) + "/lidar_argoverse2_sample/315966265259836000.bin";
    Result<std::vector<Eigen::Vector3f>> p = ReadKittiBinPoints(path);
    Result<std::vector<int>> r = ReadKittiRings(KittiRingPath(path));
    if (!p.ok() || !r.ok()) {
      std::cerr << (p.ok() ? r.status() : p.status()).ToString() << "\n";
      std::abort();
    }
    return RingSweep{std::move(p).value(), std::move(r).value()};
  }();
  return sweep;
}

void BM_ArgoverseOrganizeByRing(benchmark::State& state) {
  const RingSweep& sweep = ArgoverseSweep();
  const RingOrganizer organizer(RingOrganizer::Params{});
  std::vector<int> cell_of_point;
  for (auto _ : state) {
    Result<Scan> scan = organizer.Organize(sweep.points, sweep.rings, &cell_of_point);
    benchmark::DoNotOptimize(scan);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sweep.points.size()));
}
BENCHMARK(BM_ArgoverseOrganizeByRing)->Unit(benchmark::kMillisecond);

void BM_ArgoverseOrganizeWithoutRing(benchmark::State& state) {
  const RingSweep& sweep = ArgoverseSweep();
  const ScanOrganizer organizer(ScanOrganizer::Params{});
  std::vector<int> cell_of_point;
  for (auto _ : state) {
    Result<Scan> scan = organizer.Organize(sweep.points, &cell_of_point);
    benchmark::DoNotOptimize(scan);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sweep.points.size()));
}
BENCHMARK(BM_ArgoverseOrganizeWithoutRing)->Unit(benchmark::kMillisecond);

// The second stage alone: FloorLabeller on that grid. Arg as above.
void BM_KittiLabelGrid(benchmark::State& state) {
  Result<Scan> scan = ScanOrganizer(ScanOrganizer::Params{}).Organize(KittiPoints());
  if (!scan.ok()) {
    std::cerr << scan.status().ToString() << "\n";
    std::abort();
  }
  const FloorLabeller labeller(KittiLabellerParams(state.range(0)));
  for (auto _ : state) {
    Result<LabelGrid> labels = labeller.Label(*scan);
    benchmark::DoNotOptimize(labels);
  }
  state.SetItemsProcessed(state.iterations() * scan->size());
}
BENCHMARK(BM_KittiLabelGrid)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
