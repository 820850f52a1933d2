#include "tools/eval/floor_evaluation.h"

#include <chrono>
#include <filesystem>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tools/eval/parallel.h"
#include "tools/eval/range_examples.h"
#include "tools/sim/mesh_scenes.h"

namespace silhouette::eval {
namespace {

struct Shape {
  sim::FloorShape shape;
  const char* name;
};

constexpr Shape kShapes[] = {{sim::FloorShape::kFlat, "generated, flat floor"},
                             {sim::FloorShape::kTilted, "generated, tilted floor"},
                             {sim::FloorShape::kUneven, "generated, uneven floor"}};

// The targets: F1 >= 0.98 on the generated scans, >= 98.4 % (Patchwork++'s) on
// SemanticKITTI.
constexpr double kGeneratedTargetF1 = 0.98;
constexpr double kKittiTargetF1 = 0.984;

// Offset of the floor rooms' seeds: apart from the range evaluation's streams.
constexpr uint64_t kFloorSeedOffset = 0xF1002;

// One generated scan: the room of (seed, shape, index), captured and labelled.
struct ScanResult {
  Status status;
  FloorScore score;
  int64_t points = 0;
  double ms = 0;
};

ScanResult RunGeneratedScan(const sim::MeshCatalog& catalog, const FloorEvalOptions& o,
                            sim::FloorShape shape, int shape_index, int index) {
  ScanResult out;
  sim::MeshSceneParams params;
  params.floor = shape;
  params.num_objects = o.objects;
  const uint64_t seed =
      (o.seed + kFloorSeedOffset) * 0x9E3779B97F4A7C15ull + (uint64_t(shape_index) << 32) + index;
  Result<sim::MeshSceneSample> sample = sim::MakeMeshScene(params, catalog, seed);
  if (!sample.ok()) {
    out.status = sample.status();
    return out;
  }
  SyntheticScanner::Params scanner_params;
  scanner_params.points_per_line = o.points_per_line;
  scanner_params.lines = o.lines;
  Result<SyntheticScan> scan =
      SyntheticScanner(scanner_params).Capture(sample->scene, sample->scanner_pose, ~seed);
  if (!scan.ok()) {
    out.status = scan.status();
    return out;
  }
  const FloorLabeller labeller(o.scanner_labeller);
  const double t0 = ThreadCpuMs();
  Result<LabelGrid> labels = labeller.Label(scan->scan);
  out.ms = ThreadCpuMs() - t0;
  if (!labels.ok()) {
    out.status = labels.status();
    return out;
  }
  Result<FloorScore> score = ScoreGeneratedScan(*scan, *labels);
  if (!score.ok()) {
    out.status = score.status();
    return out;
  }
  out.score = *score;
  out.points = scan->scan.CountValid();
  return out;
}

// The KITTI rows, or NotFound when a file of the scan is missing.
Result<std::vector<FloorCase>> RunKitti(const FloorEvalOptions& o) {
  const std::string base = o.data_dir + "/" + o.kitti_scan;
  for (const char* ext : {".bin", ".label"}) {
    if (!std::filesystem::exists(base + ext)) return Status::NotFound(base + ext + ": not found");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector3f> points,
                              ReadKittiBinPoints(base + ".bin"));
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<uint32_t> truth,
                              ReadSemanticKittiLabels(base + ".label"));
  if (truth.size() != points.size()) {
    return Status::DataLoss(base + ".label: " + std::to_string(truth.size()) + " labels for " +
                            std::to_string(points.size()) + " points");
  }
  const std::string scan_name =
      "SemanticKITTI " + std::filesystem::path(o.kitti_scan).filename().string();
  std::vector<FloorCase> rows;
  for (bool preset : {true, false}) {
    const CloudFloorLabeller labeller(preset ? o.kitti_labeller : o.kitti_paper_labeller);
    FloorCase row;
    row.name = scan_name;
    row.labeller = preset ? "KittiHdl64()" : "Params{} (paper)";
    if (preset) row.target_f1 = kKittiTargetF1;
    std::vector<PointLabel> first;
    double ms = 0;
    for (int r = 0; r < o.kitti_repeats; ++r) {
      const double t0 = ThreadCpuMs();
      Result<std::vector<PointLabel>> labels = labeller.Label(points);
      ms += ThreadCpuMs() - t0;
      if (!labels.ok()) return labels.status().WithPrefix(base + ".bin");
      if (r == 0) first = std::move(labels).value();
    }
    SILHOUETTE_ASSIGN_OR_RETURN(const FloorScore score, ScoreFloor(first, truth));
    row.AddScan(score, static_cast<int64_t>(points.size()), ms / o.kitti_repeats);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

Status FloorEvalOptions::Validate() const {
  auto positive = [](int v, const char* name) {
    return v >= 1 ? Status::Ok()
                  : Status::InvalidArgument(std::string("FloorEvalOptions.") + name +
                                            ": must be >= 1, got " + std::to_string(v));
  };
  SILHOUETTE_RETURN_IF_ERROR(positive(scans_per_shape, "scans_per_shape"));
  SILHOUETTE_RETURN_IF_ERROR(positive(points_per_line, "points_per_line"));
  SILHOUETTE_RETURN_IF_ERROR(positive(lines, "lines"));
  SILHOUETTE_RETURN_IF_ERROR(positive(objects, "objects"));
  SILHOUETTE_RETURN_IF_ERROR(positive(kitti_repeats, "kitti_repeats"));
  SILHOUETTE_RETURN_IF_ERROR(positive(threads, "threads"));
  SILHOUETTE_RETURN_IF_ERROR(scanner_labeller.Validate().WithPrefix("scanner_labeller"));
  SILHOUETTE_RETURN_IF_ERROR(kitti_labeller.Validate().WithPrefix("kitti_labeller"));
  SILHOUETTE_RETURN_IF_ERROR(kitti_paper_labeller.Validate().WithPrefix("kitti_paper_labeller"));
  if (data_dir.empty()) return Status::InvalidArgument("FloorEvalOptions.data_dir: must be set");
  return Status::Ok();
}

void FloorCase::AddScan(const FloorScore& s, int64_t scan_points, double labelling_ms) {
  score.true_positives += s.true_positives;
  score.false_positives += s.false_positives;
  score.false_negatives += s.false_negatives;
  score.ignored += s.ignored;
  points += scan_points;
  ++scans;
  total_ms_ += labelling_ms;
  ms_per_scan = total_ms_ / scans;
}

FloorProtocol GeneratedScanProtocol() {
  FloorProtocol p;
  p.ground_classes = {static_cast<uint32_t>(SurfaceKind::kFloor)};
  p.ignored_classes = {};
  return p;
}

Result<FloorScore> ScoreGeneratedScan(const SyntheticScan& scan, const LabelGrid& labels) {
  const size_t n = static_cast<size_t>(scan.scan.size());
  if (labels.size() != n || scan.kind.size() != n || scan.scan.valid.size() != n) {
    return Status::InvalidArgument("ScoreGeneratedScan: " + std::to_string(labels.size()) +
                                   " labels and " + std::to_string(scan.kind.size()) +
                                   " ground-truth kinds for " + std::to_string(n) + " cells");
  }
  std::vector<PointLabel> point_labels;
  std::vector<uint32_t> truth;
  point_labels.reserve(n);
  truth.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (!scan.scan.valid[i]) continue;  // no return: not a point
    point_labels.push_back(labels[i]);
    truth.push_back(static_cast<uint32_t>(scan.kind[i]));
  }
  return ScoreFloor(point_labels, truth, GeneratedScanProtocol());
}

Result<FloorReport> RunFloorEvaluation(const sim::MeshCatalog& catalog,
                                       const FloorEvalOptions& options,
                                       const std::function<void(const std::string&)>& log) {
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  const auto start = std::chrono::steady_clock::now();
  FloorReport report;
  report.options = options;
  const int per_shape = options.scans_per_shape;
  const int shapes = static_cast<int>(std::size(kShapes));
  std::vector<ScanResult> results(static_cast<size_t>(shapes * per_shape));
  ParallelFor(shapes * per_shape, options.threads, [&](int j) {
    const int s = j / per_shape;
    results[j] = RunGeneratedScan(catalog, options, kShapes[s].shape, s, j % per_shape);
  });
  for (int s = 0; s < shapes; ++s) {
    FloorCase row;
    row.name = kShapes[s].name;
    row.labeller = "Params{} (paper)";
    row.target_f1 = kGeneratedTargetF1;
    for (int i = 0; i < per_shape; ++i) {
      const ScanResult& r = results[s * per_shape + i];
      if (!r.status.ok()) {
        return r.status.WithPrefix(row.name + ", scan " + std::to_string(i));
      }
      row.AddScan(r.score, r.points, r.ms);
    }
    if (log) {
      log("floor: " + row.name + ": F1 " + std::to_string(row.score.f1()) + " over " +
          std::to_string(row.scans) + " scans");
    }
    report.cases.push_back(std::move(row));
  }
  Result<std::vector<FloorCase>> kitti = RunKitti(options);
  if (kitti.ok()) {
    for (FloorCase& row : *kitti) {
      if (log)
        log("floor: " + row.name + ", " + row.labeller + ": F1 " + std::to_string(row.score.f1()));
      report.cases.push_back(std::move(row));
    }
  } else if (kitti.status().code() == StatusCode::kNotFound) {
    report.kitti_missing = kitti.status().message();
    if (log) log("floor: SemanticKITTI rows left out: " + report.kitti_missing);
  } else {
    return kitti.status();
  }
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace silhouette::eval
