// The client's store commands (admin scope; SQLite stores only, UNIMPLEMENTED on
// PostgreSQL, which pg_dump backs up):
//   silhouette store backup FILE    a consistent copy of the whole store, while it serves
//   silhouette store restore FILE   the store replaced by a backup (checked first)
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "client/client_common.h"

namespace silhouette {

class StoreCommands {
 public:
  // Adds `store` with `backup` and `restore` to `app`; bound to this object, which must
  // outlive app.parse().
  explicit StoreCommands(CLI::App& app);
  StoreCommands(const StoreCommands&) = delete;
  StoreCommands& operator=(const StoreCommands&) = delete;

  bool chosen() const { return store_->parsed(); }
  // Runs the chosen subcommand; returns the process's exit code (client_common.h).
  int Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const;

 private:
  CLI::App* store_ = nullptr;
  CLI::App* backup_ = nullptr;
  std::string file_;
};

}  // namespace silhouette
