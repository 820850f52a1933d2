// The one mapping from library Status to grpc::Status (after Triton's grpc_utils).
#pragma once

#include <grpcpp/support/status.h>

#include "silhouette/core/status.h"

namespace silhouette {

grpc::Status ToGrpc(const Status& status);

}  // namespace silhouette
