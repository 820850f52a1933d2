#include "server/grpc/status_mapping.h"

namespace silhouette {

grpc::Status ToGrpc(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // StatusCode numbers equal grpc::StatusCode's by construction (core/status.h).
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(status.code())),
                      status.message());
}

}  // namespace silhouette
