// Floor labelling against ground truth, the floor section of `silhouette-eval
// range`: precision, recall and F1 of the labels "floor" of
//  - generated scans: seeded mesh rooms (tools/sim/mesh_scenes.h, objects of every
//    default class) with a flat, a tilted (up to 3 deg) and an uneven floor (tilted, plus
//    two undulations up to 1 cm), scanned by the virtual 3DLS (SyntheticScanner, 1 cm
//    range noise, scanner 0.5 m up) and labelled by FloorLabeller on the organized scan
//    (Stiene 2006 sec. 2). Protocol: only cells with a return are points (no-return
//    cells are not scored); ground truth floor = points of SurfaceKind kFloor; ceiling,
//    wall and object points are not floor; no class is ignored. Recall = TP / ground-
//    truth floor points, precision = TP / points labelled floor;
//  - the real SemanticKITTI scan (lidar_semantickitti_sample/000000.bin + .label, HDL-64E)
//    labelled by CloudFloorLabeller from its raw points and scored over every point with
//    ScoreFloor's default protocol (Patchwork++'s without vegetation, floor_metrics.h).
// A case's counts are summed over its scans before P, R and F1 are taken (a scan weighs
// by its points; P and R are not averages of per-scan figures). Times: thread CPU time of
// the labelling call alone (FloorLabeller::Label; for KITTI CloudFloorLabeller::Label,
// raw points to one label per point), mean per scan. The result depends on the seed
// alone, not on the number of threads. Free functions: thread-compatible.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/floor/cloud_floor_labeller.h"
#include "silhouette/floor/floor_labeller.h"
#include "silhouette/floor/floor_metrics.h"
#include "silhouette/synth/synthetic_scanner.h"
#include "tools/sim/mesh_catalog.h"

namespace silhouette::eval {

struct FloorEvalOptions {
  // Shared data folder: the meshes (through the catalogue passed in) and kitti_scan.
  std::string data_dir;
  // Generated scans per floor shape (flat, tilted, uneven), each its own seeded room.
  // 20 give about 1.5 million floor points per shape at 361 x 500 (4 s on two cores,
  // mostly ray casting); fewer for quick runs.
  int scans_per_shape = 20;
  // Scanner resolution (sec. 1.2: 181/361/721 points per line, 250/500 lines) and
  // objects per room; the range evaluation passes its own.
  int points_per_line = 361;
  int lines = 500;
  int objects = 6;
  // The labeller of the generated 3DLS scans: the paper's rule (sec. 2).
  FloorLabeller::Params scanner_labeller;
  // The SemanticKITTI scan, below data_dir, without extension (.bin and .label). When
  // either file is missing its rows are left out and FloorReport::kitti_missing says so.
  std::string kitti_scan = "lidar_semantickitti_sample/000000";
  // Our HDL-64E preset (the target), and the paper's rule on the same scan as a
  // measurement of how far the 3DLS rule carries.
  CloudFloorLabeller::Params kitti_labeller = CloudFloorLabeller::Params::KittiHdl64();
  CloudFloorLabeller::Params kitti_paper_labeller;
  // The KITTI scan is labelled this many times per labeller for a steadier mean time
  // (the labels are the same every time; those of the first run are scored).
  int kitti_repeats = 20;
  int threads = 1;
  uint64_t seed = 1;

  // OK, or InvalidArgument naming the bad field (here or in a labeller's Params).
  Status Validate() const;
};

// One row: a data set (a floor shape or the KITTI scan) labelled with one Params.
struct FloorCase {
  std::string name;      // "generated, flat floor", "SemanticKITTI 000000"
  std::string labeller;  // which Params
  int scans = 0;
  int64_t points = 0;      // scored points, summed over the scans
  FloorScore score;        // TP, FP, FN, ignored, summed over the scans
  double ms_per_scan = 0;  // mean thread CPU time of the labelling
  double target_f1 = -1;   // the target; < 0: none

  // Adds one scan: its counts to `score`, its points and labelling time to the totals.
  void AddScan(const FloorScore& scan_score, int64_t scan_points, double labelling_ms);

 private:
  double total_ms_ = 0;
};

struct FloorReport {
  FloorEvalOptions options;  // what was run
  // Generated shapes in the order flat, tilted, uneven; then the KITTI rows (preset,
  // paper's rule) unless the scan is missing.
  std::vector<FloorCase> cases;
  std::string kitti_missing;  // why the KITTI rows are absent; empty when present
  double wall_seconds = 0;
};

// The generated-scan protocol above as a FloorProtocol over SurfaceKind numbers: ground
// classes {kFloor}, nothing ignored.
FloorProtocol GeneratedScanProtocol();

// Scores the labels of one generated scan by that protocol over the cells with a return.
// InvalidArgument when labels or ground truth do not match the grid.
Result<FloorScore> ScoreGeneratedScan(const SyntheticScan& scan, const LabelGrid& labels);

// Runs every case. InvalidArgument for bad options; errors of the scene builder, the
// scanner and the labellers; DataLoss for a corrupt KITTI file or one whose labels do not
// match its points (a missing one is no error, see kitti_missing). `log` gets a line per
// case (may be empty).
Result<FloorReport> RunFloorEvaluation(const sim::MeshCatalog& catalog,
                                       const FloorEvalOptions& options,
                                       const std::function<void(const std::string&)>& log);

// Markdown section: the table of every case beside the targets and the figures the
// issue gives for Patchwork++ and linefit on SemanticKITTI (measured on this machine with
// the same protocol), the protocol, the note on a missing KITTI scan, the wall time.
std::string FormatFloorMarkdown(const FloorReport& report);

}  // namespace silhouette::eval
