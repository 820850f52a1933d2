// What the silhouette-sim and silhouette-eval subcommands share: where the shared data
// is by default, and how an error ends a command. Header-only; compiled into both
// executables, whose targets define SILHOUETTE_DEFAULT_SHARED_DATA.
#pragma once

#include <cstdlib>
#include <iostream>
#include <string>

#include "silhouette/core/status.h"

namespace silhouette::sim {

// $SILHOUETTE_SHARED_DATA when set, else the build's ../shared/data.
inline std::string DefaultSharedDataDir() {
  if (const char* env = std::getenv("SILHOUETTE_SHARED_DATA"); env != nullptr && *env != '\0') {
    return env;
  }
  return SILHOUETTE_DEFAULT_SHARED_DATA;
}

// Prints "error: <status>" on stderr; returns the exit code 1.
inline int FailWith(const Status& status) {
  std::cerr << "error: " << status.ToString() << "\n";
  return 1;
}

}  // namespace silhouette::sim
