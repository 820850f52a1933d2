// The client's range-scan commands (Stiene et al. 2006), beside class_commands.h,
// store_commands.h and stereo_commands.h:
//   silhouette recognize FILE [--class C ...] [--descriptor D ...] [--min-margin M]
//       [--annotate out.png] [--stream] [--optical-frame]
//   silhouette recognize FILE.bag --topic T [--class C ...] [--descriptor D ...]
//       [--min-margin M] [--stream]
//   silhouette examples add CLASS FILES... (--box x0,y0,z0,x1,y1,z1 | --indices FILE|auto
//       | --labels FILE|auto [--label-values V,...] | --mask PNG | --silhouette)
//   silhouette train CLASS [--descriptor D ...] [--target-fp-rate R]
//       [--other-classes distinct|all|none]
// Scans are read from .3d, .pcd, .ply or .bin (KITTI) files and sent as organized
// clouds; `recognize` streams a scan larger than --max-message-mb (or with --stream).
// A ROS 1 bag's sensor_msgs/PointCloud2 messages on --topic are sent as published (the
// node's packing, client/bag_clouds.h), one call each, and answered by one JSON line
// each ({"message", "stamp", "seq", "frame_id", "topic", "response" | "error"}); a
// refused message does not stop the rest, and makes the command exit 1.
// `examples add` sends one AddExamples call per file, so a scan the server refuses
// (INVALID_ARGUMENT) is reported and the others are still stored; the command then
// exits 1. --indices and --labels are in the scan file's own point order, mapped to the
// cells of the cloud sent.
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/client_common.h"

namespace silhouette {

class RangeCommands {
 public:
  // Adds `recognize`, `examples add` and `train` to `app`. The options are bound to this
  // object: it must outlive app.parse().
  explicit RangeCommands(CLI::App& app);
  RangeCommands(const RangeCommands&) = delete;
  RangeCommands& operator=(const RangeCommands&) = delete;

  // Whether the parsed command line chose one of them.
  bool chosen() const { return recognize_->parsed() || examples_->parsed() || train_->parsed(); }
  // Runs the chosen command; returns the process's exit code (client_common.h).
  int Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

 private:
  int Recognize(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;
  int RecognizeBag(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;
  // The recognize flags as request options.
  v1::RecognizeOptions Options() const;
  int AddExamples(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;
  int Train(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

  CLI::App* recognize_ = nullptr;
  CLI::App* examples_ = nullptr;
  CLI::App* add_ = nullptr;
  CLI::App* train_ = nullptr;
  // recognize
  std::string scan_file_, annotate_path_, bag_topic_;
  std::vector<std::string> only_classes_, descriptors_;
  double min_margin_ = 0;
  bool optical_ = false, force_stream_ = false;
  // examples add and train
  std::string class_name_;
  // examples add
  std::vector<std::string> example_files_;
  std::string box_text_, indices_file_, mask_file_, labels_file_;
  std::vector<int64_t> label_values_;
  bool silhouettes_ = false, examples_optical_ = false;
  // train
  std::vector<std::string> train_descriptors_;
  std::optional<double> target_fp_rate_;
  std::string other_classes_ = "distinct";
};

}  // namespace silhouette
