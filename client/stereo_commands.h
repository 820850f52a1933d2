// The client's stereo commands (Byeon 2010), beside range_commands.h's range ones:
//   silhouette stereo add --class NAME --left L.png --right R.png [--left ... --right ...]
//       (--calibration C.yml | --ros-left l.yaml --ros-right r.yaml)
//       (--mask M.png ... | --box x,y,w,h ...)
//   silhouette stereo recognize --left L.png --right R.png (--calibration C.yml | --ros-...)
//       [--class X ...] [--rule thesis|fused] [--annotate out.png]
// `add` sends every pair in one AddStereoExamples call, so they are stored all or none.
// Images are sent as their PNG/JPEG bytes (other formats OpenCV reads are re-encoded
// as PNG); calibration files as their text, parsed by the server.
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "client/client_common.h"

namespace silhouette {

class StereoCommands {
 public:
  // Adds `stereo` with its subcommands `add` and `recognize` to `app`. The options are
  // bound to this object: it must outlive app.parse().
  explicit StereoCommands(CLI::App& app);
  StereoCommands(const StereoCommands&) = delete;
  StereoCommands& operator=(const StereoCommands&) = delete;

  // Whether the parsed command line chose `stereo`.
  bool chosen() const { return stereo_->parsed(); }
  // Runs the chosen subcommand; returns the process's exit code (client_common.h).
  int Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

 private:
  struct Calibration {
    std::string opencv_file, ros_left, ros_right;
  };
  int Add(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;
  int Recognize(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

  CLI::App* stereo_ = nullptr;
  CLI::App* add_ = nullptr;
  CLI::App* recognize_ = nullptr;
  // stereo add
  std::string class_name_;
  std::vector<std::string> add_left_, add_right_, masks_, boxes_;
  Calibration add_calibration_;
  // stereo recognize
  std::string left_, right_, rule_, annotate_path_;
  std::vector<std::string> classes_;
  Calibration calibration_;
};

}  // namespace silhouette
