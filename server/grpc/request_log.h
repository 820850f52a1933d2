// One structured log line per RPC (method, peer, status code, duration, request id),
// written by a gRPC server interceptor so that no handler has to remember it.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <string>

#include "server/core/json_log.h"  // JsonEscape, for the front end's log lines

namespace silhouette {

class ServiceMetrics;

// `metrics` (may be null; must outlive the server) also counts each RPC by method and
// status code, with its latency.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRequestLogInterceptor(
    ServiceMetrics* metrics = nullptr);

}  // namespace silhouette
