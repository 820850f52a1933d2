// The front end's translation of request messages that carry training data into the
// service core's types (after Triton's split: the wire stays out of the core), kept
// apart from the gRPC handlers so the fuzz targets (fuzz/) and tests reach it directly.
// Any message gives examples or an InvalidArgument naming the field, never a crash.
// Thread-safe.
#pragma once

#include <vector>

#include "proto/convert.h"
#include "server/core/service_core.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// The examples of an AddExamplesRequest: silhouette images, or scans with the object
// marked by a box, point indices or a mask over the scan's range image (rendered with
// `segmenter`'s renderer). Does not check the class name or the number of examples.
Result<std::vector<ServiceCore::Example>> ExamplesFromProto(const v1::AddExamplesRequest& request,
                                                            const ConvertLimits& limits,
                                                            const Segmenter& segmenter);

}  // namespace silhouette
