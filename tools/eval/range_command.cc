#include "tools/eval/range_command.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <thread>

#include "tools/eval/range_evaluation.h"
#include "tools/eval/report_output.h"
#include "tools/sim/command_support.h"

namespace silhouette::eval {
namespace {

// Filled by CLI11 when the subcommand is parsed.
struct RangeFlags {
  RangeOptions options;
  double heading_spread_deg = 30;
  std::string protocol = "paper";
  std::string split = "dev";
  std::string sensor = "3dls";
  bool no_detection = false;
  bool no_basis_sweep = false;
  bool no_occlusion = false;
  bool no_floor = false;
  std::string output;
};

RangeFlags& Flags() {
  static RangeFlags flags;
  return flags;
}

}  // namespace

CLI::App* AddRangeCommand(CLI::App& app) {
  RangeFlags& f = Flags();
  RangeOptions& o = f.options;
  o.threads = std::max(1u, std::thread::hardware_concurrency());
  o.data_dir = sim::DefaultSharedDataDir();
  CLI::App* cmd = app.add_subcommand(
      "range", "Generated mesh scans, class person: Tables 1 and 2, Figs. 8 and 9 (Stiene 2006)");
  cmd->add_option("--data", o.data_dir,
                  "Shared data folder with meshes_sweethome3d/ (default: $SILHOUETTE_SHARED_DATA "
                  "or the build's)")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--train-positives", o.train_positives, "Training positive contours")
      ->capture_default_str();
  cmd->add_option("--train-negatives", o.train_negatives, "Training negative contours")
      ->capture_default_str();
  cmd->add_option("--test-positives", o.test_positives, "Test positive contours")
      ->capture_default_str();
  cmd->add_option("--test-negatives", o.test_negatives, "Test negative contours")
      ->capture_default_str();
  cmd->add_option("--max-scans", o.max_scans, "Give up when a stream needs more scans")
      ->capture_default_str();
  cmd->add_option("--detection-scans", o.detection_scans,
                  "Test scans of Table 2 and Fig. 9 (one person each); 0 = the protocol's "
                  "(paper 30, wild 40)")
      ->capture_default_str();
  cmd->add_option("--protocol", f.protocol,
                  "Scan conditions: paper (Stiene 2006 sec. 5) or wild (any heading, tilted "
                  "floor and no pose, occlusion, carried objects, short persons, contact, "
                  "mixed pixels, dropouts, range noise)")
      ->check(CLI::IsMember({"paper", "wild"}))
      ->capture_default_str();
  cmd->add_option("--split", f.split, "Meshes and seeds: dev (decide here) or test (run to report)")
      ->check(CLI::IsMember({"dev", "test"}))
      ->capture_default_str();
  cmd->add_option("--sensor", f.sensor,
                  "3dls (the paper's tilting line scanner, 180 deg) or lidar64 (a 64-beam "
                  "spinning lidar, 360 deg, 1.73 m high, in rooms and open outdoor spaces; "
                  "persons 2-15 m away; no floor section) or depthcam (a Kinect-class depth "
                  "camera, 640 x 480, 1 m high, persons 1.5-4.3 m away)")
      ->check(CLI::IsMember({"3dls", "lidar64", "depthcam"}))
      ->capture_default_str();
  cmd->add_option("--outdoor-share", o.scenes.lidar.outdoor_share,
                  "lidar64: share of the scans in open outdoor spaces (the rest in rooms)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--train-scans", o.train_scans,
                  "Few-shot: train from exactly this many marked scans (0 = until the "
                  "training counts are reached)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--basis-sizes", o.basis_sizes, "Fig. 8: Eigen-CSS basis sizes")
      ->capture_default_str()
      ->delimiter(',');
  cmd->add_option("--cut-fractions", o.cut_fractions, "Fig. 9: fractions cut away, rising from 0")
      ->capture_default_str()
      ->delimiter(',');
  cmd->add_flag("--no-detection", f.no_detection, "Skip Table 2");
  cmd->add_flag("--no-basis-sweep", f.no_basis_sweep, "Skip Fig. 8");
  cmd->add_flag("--no-occlusion", f.no_occlusion, "Skip Fig. 9");
  cmd->add_flag("--no-floor", f.no_floor, "Skip the floor labelling section");
  cmd->add_option("--floor-scans", o.floor_scans_per_shape,
                  "Floor section: generated scans per floor shape (flat, tilted, uneven)")
      ->capture_default_str();
  cmd->add_option("--points-per-line", o.scenes.points_per_line, "Scanner columns: 181, 361, 721")
      ->capture_default_str();
  cmd->add_option("--lines", o.scenes.lines, "Scanner rows: 250 or 500")->capture_default_str();
  cmd->add_option("--objects", o.scenes.objects, "Objects per room, the person included")
      ->capture_default_str();
  cmd->add_option("--heading-spread", f.heading_spread_deg,
                  "Paper protocol: persons face the scanner within +- this (deg)")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.seed, "Seeds every scene, scan and fold")->capture_default_str();
  cmd->add_option("--plot-dir", o.plot_dir, "Write the ROC, Fig. 8 and Fig. 9 plots (PNG) here");
  cmd->add_option("--output", f.output, "Also write the markdown to this file");
  return cmd;
}

int RunRangeCommand() {
  RangeFlags& f = Flags();
  RangeOptions& o = f.options;
  o.scenes.heading_spread = Degrees(f.heading_spread_deg);
  o.scenes.protocol = *ParseProtocol(f.protocol);  // checked by CLI11
  o.scenes.split = *ParseSplit(f.split);
  o.scenes.sensor = *ParseSensor(f.sensor);  // checked by CLI11
  o.run_detection = !f.no_detection;
  o.run_basis_sweep = !f.no_basis_sweep;
  o.run_occlusion = !f.no_occlusion;
  o.run_floor = !f.no_floor;
  // --threads is the parallelism: OpenCV's own pool would oversubscribe the cores.
  cv::setNumThreads(1);
  Result<RangeReport> report = RunRangeEvaluation(o, &std::cerr);
  if (!report.ok()) {
    std::cerr << "error: " << report.status().ToString() << "\n";
    return 1;
  }
  const std::string markdown = FormatRangeMarkdown(*report, o);
  return PrintReport(markdown, f.output) ? 0 : 1;
}

}  // namespace silhouette::eval
