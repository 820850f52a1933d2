#include "tools/eval/range_scans_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "silhouette/scan/readers/scan_reader.h"
#include "tools/eval/parallel.h"
#include "tools/eval/range_dataset.h"
#include "tools/sim/command_support.h"

namespace silhouette::eval {
namespace {

struct RangeScansFlags {
  RangeSceneOptions scenes;
  std::string data_dir;
  std::string protocol = "paper";
  std::string split = "dev";
  std::string stream = "test";
  std::string sensor = "3dls";
  double heading_spread_deg = 30;
  int first = kDetectionScanOffset;
  int count = 40;
  uint64_t seed = 1;
  int threads = 1;
  std::string out_dir;
};

RangeScansFlags& Flags() {
  static RangeScansFlags flags;
  return flags;
}

Status WritePersonLabels(const std::vector<uint8_t>& marked, const std::string& path) {
  std::string text;
  text.reserve(2 * marked.size());
  for (uint8_t m : marked) text += m != 0 ? "1\n" : "0\n";
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.good()) return Status::FailedPrecondition("cannot write " + path);
  return Status::Ok();
}

}  // namespace

CLI::App* AddRangeScansCommand(CLI::App& app) {
  RangeScansFlags& f = Flags();
  f.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  f.data_dir = sim::DefaultSharedDataDir();
  CLI::App* cmd = app.add_subcommand(
      "range-scans", "Write the range evaluation's generated scans (PCD + per-point labels)");
  cmd->add_option("--data", f.data_dir, "Shared data folder with meshes_sweethome3d/")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--protocol", f.protocol, "Scan conditions: paper or wild")
      ->check(CLI::IsMember({"paper", "wild"}))
      ->capture_default_str();
  cmd->add_option("--split", f.split, "Meshes and seeds: dev or test")
      ->check(CLI::IsMember({"dev", "test"}))
      ->capture_default_str();
  cmd->add_option("--sensor", f.sensor,
                  "3dls (the paper's tilting line scanner), lidar64 or depthcam (the sensors "
                  "of `range --sensor`)")
      ->check(CLI::IsMember({"3dls", "lidar64", "depthcam"}))
      ->capture_default_str();
  cmd->add_option("--stream", f.stream,
                  "train (the training meshes) or test (the split's evaluation meshes)")
      ->check(CLI::IsMember({"train", "test"}))
      ->capture_default_str();
  cmd->add_option("--first", f.first,
                  "Index of the first scan; the evaluation's detection scans start at 1000000")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--count", f.count, "Scans to write")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--heading-spread", f.heading_spread_deg,
                  "Paper protocol: persons face the scanner within +- this (deg)")
      ->capture_default_str();
  cmd->add_option("--seed", f.seed, "The evaluation's seed")->capture_default_str();
  cmd->add_option("--threads", f.threads, "Worker threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", f.out_dir, "Folder to write into (created)")->required();
  return cmd;
}

int RunRangeScansCommand() {
  RangeScansFlags& f = Flags();
  f.scenes.protocol = *ParseProtocol(f.protocol);  // checked by CLI11
  f.scenes.split = *ParseSplit(f.split);
  f.scenes.sensor = *ParseSensor(f.sensor);
  f.scenes.heading_spread = Degrees(f.heading_spread_deg);
  if (Status st = f.scenes.Validate(); !st.ok()) return sim::FailWith(st);
  std::error_code ec;
  std::filesystem::create_directories(f.out_dir, ec);
  if (ec) return sim::FailWith(Status::FailedPrecondition("cannot create " + f.out_dir));
  Result<sim::MeshCatalog> catalog = sim::MeshCatalog::LoadSharedData(f.data_dir);
  if (!catalog.ok()) return sim::FailWith(catalog.status());
  cv::setNumThreads(1);

  const bool train = f.stream == "train";
  std::vector<std::string> lines(f.count);
  std::vector<Status> errors(f.count, Status::Ok());
  ParallelFor(f.count, f.threads, [&](int k) {
    const int index = f.first + k;
    Result<RangeScan> scan = MakeRangeScan(*catalog, f.scenes, train, index, f.seed);
    if (!scan.ok()) {
      errors[k] = scan.status();
      return;
    }
    // The 3DLS scans keep their names; a lidar scan says so.
    const std::string protocol = f.sensor == "3dls" ? f.protocol : f.sensor + "-" + f.protocol;
    char name[96];
    std::snprintf(name, sizeof(name), "%s-%s-%s-%07d", f.split.c_str(), f.stream.c_str(),
                  protocol.c_str(), index);
    const std::string base = (std::filesystem::path(f.out_dir) / name).string();
    if (Status st = WritePcdBinary(scan->scan.scan, base + ".pcd"); !st.ok()) {
      errors[k] = st;
      return;
    }
    if (Status st = WritePersonLabels(scan->marked, base + ".labels"); !st.ok()) {
      errors[k] = st;
      return;
    }
    char line[512];
    std::snprintf(line, sizeof(line), "%s\t%s\t%.2f\t%d\t%d\t%d\t%.2f\t%.3f", name,
                  scan->person_model.c_str(), scan->person_height_m, scan->carrying ? 1 : 0,
                  scan->in_contact ? 1 : 0, scan->has_ceiling ? 1 : 0, scan->floor_tilt_deg,
                  scan->occluded_fraction);
    lines[k] = line;
  });
  for (const Status& st : errors) {
    if (!st.ok()) return sim::FailWith(st);
  }
  std::printf(
      "scan\tperson_model\theight_m\tcarrying\tcontact\tceiling\tfloor_tilt_deg\t"
      "occluded\n");
  for (const std::string& line : lines) std::printf("%s\n", line.c_str());
  return 0;
}

}  // namespace silhouette::eval
