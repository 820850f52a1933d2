// What every command of the `silhouette` client shares: the global flags, the channel,
// deadlines, error reporting and JSON output.
#pragma once

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "silhouette/core/status.h"

namespace silhouette {

struct GlobalFlags {
  std::string server = "127.0.0.1:50051";
  bool json = false;
  double timeout_s = 60;
  int max_message_mb = 64;
};

std::shared_ptr<grpc::Channel> Connect(const GlobalFlags& g);

// The call's deadline: now + g.timeout_s.
void SetDeadline(grpc::ClientContext& ctx, const GlobalFlags& g);

// Prints "error: CODE: message" to stderr. Exit codes: 2 + the gRPC code for a failed
// call, 1 for a local error (a file, an argument).
int Fail(const grpc::Status& s);
int Fail(const Status& s);

// The message as JSON with the proto's field names, to stdout.
void PrintJson(const google::protobuf::Message& m);

}  // namespace silhouette
