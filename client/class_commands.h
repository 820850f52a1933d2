// The client's class commands, beside range_commands.h and stereo_commands.h:
//   silhouette class create NAME [--description D] | list | get NAME | delete NAME
//   silhouette class export NAME FILE | import FILE [--as NEW]
//   silhouette class versions NAME          every stored model version, oldest first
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

// A class as `class get` shows it: name, version, examples, calibration, stereo
// signature, one line per descriptor model.
void PrintClass(const v1::ClassInfo& c);

class ClassCommands {
 public:
  // Adds `class` with its subcommands to `app`. The options are bound to this object: it
  // must outlive app.parse().
  explicit ClassCommands(CLI::App& app);
  ClassCommands(const ClassCommands&) = delete;
  ClassCommands& operator=(const ClassCommands&) = delete;

  // Whether the parsed command line chose `class`.
  bool chosen() const { return class_->parsed(); }
  // Runs the chosen subcommand; returns the process's exit code (client_common.h).
  int Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

 private:
  int Versions(const GlobalFlags& g, v1::Models::Stub* models) const;
  int Activate(const GlobalFlags& g, v1::Models::Stub* models) const;

  CLI::App* class_ = nullptr;
  CLI::App *create_ = nullptr, *list_ = nullptr, *get_ = nullptr, *delete_ = nullptr;
  CLI::App *export_ = nullptr, *import_ = nullptr, *versions_ = nullptr, *activate_ = nullptr;
  std::string name_, description_, file_;
  int64_t version_ = 0;
};

}  // namespace silhouette
