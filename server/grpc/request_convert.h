// The front end's translation of request messages that carry training data into the
// service core's types (after Triton's split: the wire stays out of the core), kept
// apart from the gRPC handlers so the fuzz targets (fuzz/) and tests reach it directly.
// It only copies: a scan's marking is resolved into its points by the core
// (server/core/example_marking.h). Any message gives examples or an InvalidArgument
// naming the field, never a crash. Thread-safe.
#pragma once

#include <vector>

#include "proto/convert.h"
#include "server/core/service_core.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// The examples of an AddExamplesRequest: silhouette images, or scans with the marking
// the client sent (box, indices, instances, labels or a mask over the scan's range
// image; none: std::monostate, which the core refuses), indices and labels numbering the
// cloud's points as sent (`Example::cell_of_point`). Refuses what cannot be read: a
// scan, view, silhouette or mask image, an example with neither scan nor silhouette.
// Does not check the class name, the number of examples or the marking itself.
Result<std::vector<ServiceCore::Example>> ExamplesFromProto(const v1::AddExamplesRequest& request,
                                                            const ConvertLimits& limits);

}  // namespace silhouette
