// The client's model-version commands, under `class` beside client_main.cc's others:
//   silhouette class versions NAME          every stored version, oldest first
//   silhouette class activate NAME VERSION  roll the class back (or forward) to it
// A training saves the next version and makes it active; the server keeps the newest
// --keep-versions of them and the active one (docs/ARCHITECTURE.md).
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "client/client_common.h"

namespace silhouette {

class VersionCommands {
 public:
  // Adds `versions` and `activate` to the `class` command `cls`. The options are bound
  // to this object: it must outlive app.parse().
  explicit VersionCommands(CLI::App* cls);
  VersionCommands(const VersionCommands&) = delete;
  VersionCommands& operator=(const VersionCommands&) = delete;

  // Whether the parsed command line chose one of them.
  bool chosen() const { return versions_->parsed() || activate_->parsed(); }
  // Runs the chosen one; returns the process's exit code (client_common.h).
  int Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

 private:
  CLI::App* versions_ = nullptr;
  CLI::App* activate_ = nullptr;
  std::string class_name_;
  int64_t version_ = 0;
};

}  // namespace silhouette
