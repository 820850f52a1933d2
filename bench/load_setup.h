// Classes set up over RPC from generated scans (silhouette/synth demo rooms), shared by
// the load programs of bench/: silhouette-load (load_client.cc) and silhouette-soak
// (soak.cc).
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <optional>
#include <string>

#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette::bench {

// One AddExamples request for `class_name`: the scan of the demo room
// MakeDemoScene(index, seed) (captured with noise seed `seed + index`) with the largest
// instance of `object_class` marked by its point indices, so that other instances of it
// do not become negatives. nullopt when the capture fails or that instance has fewer
// than 200 points.
std::optional<v1::AddExamplesRequest> MarkedDemoScanExample(const std::string& class_name,
                                                            const std::string& object_class,
                                                            int index, uint64_t seed);

// Streams TrainClass to its end; `result` (may be null) gets the last message's result.
// `deadline_s` <= 0: no deadline.
grpc::Status TrainClass(v1::Models::Stub* models, const std::string& class_name,
                        double deadline_s = 0, v1::TrainResult* result = nullptr);

// Creates `class_name` (ALREADY_EXISTS is fine), uploads up to `scans` of
// MarkedDemoScanExample(class_name, class_name, i, seed) for i = 0 .. 4 * scans - 1
// (refused uploads are skipped), trains it and prints one line "class NAME N examples
// trained cv_auc X". False when the creation or the training failed.
bool AddClass(v1::Models::Stub* models, const std::string& class_name, int scans, uint64_t seed);

}  // namespace silhouette::bench
