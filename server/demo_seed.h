// First-start seeding: when the store holds no class at all, the server creates the
// demo class "person" and trains it from scans the project generates itself
// (silhouette/synth), so a fresh server already recognises the shipped sample scan.
#pragma once

#include "server/service_core.h"

namespace silhouette {

struct DemoSeedParams {
  // Training scans generated (each gives three views of the person + negatives).
  int scans = 40;
  // Seeds the generated scenes; the shipped sample scan uses a seed outside the range
  // used here, so it is never a training scan.
  uint64_t seed = 1000;
};

// Returns OK without doing anything when the store already has a class.
Status SeedDemoClassIfEmpty(ServiceCore& core, const DemoSeedParams& params = {});

}  // namespace silhouette
