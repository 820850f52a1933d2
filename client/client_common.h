// What every command of the `silhouette` client shares: the global flags, the channel,
// deadlines, error reporting and JSON output.
#pragma once

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "silhouette/core/result.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {

struct GlobalFlags {
  std::string server = "127.0.0.1:50051";
  bool json = false;
  double timeout_s = 60;
  int max_message_mb = 64;
  // TLS: the CA that signed the server's certificate (TLS on when set), and the
  // client's own certificate and key for a server that requires them (mutual TLS).
  std::string tls_ca, tls_cert, tls_key;
  // Bearer token sent with every call (--token, else $SILHOUETTE_TOKEN).
  std::string token;
};

// Errors: InvalidArgument when a TLS file cannot be read or only one of cert and key
// is given.
Result<std::shared_ptr<grpc::Channel>> Connect(const GlobalFlags& g);

// Readies a call's context: deadline now + g.timeout_s, and the bearer token.
void PrepareCall(grpc::ClientContext& ctx, const GlobalFlags& g);

// Prints "error: CODE: message" to stderr. Exit codes: 2 + the gRPC code for a failed
// call, 1 for a local error (a file, an argument).
int Fail(const grpc::Status& s);
int Fail(const Status& s);

// The message as JSON with the proto's field names, to stdout.
void PrintJson(const google::protobuf::Message& m);

// One descriptor's model (kernel, C, gamma, threshold, CV figures, training set) as an
// indented line, to stdout: what `class get` and `class versions` show of each.
void PrintDescriptorModel(const v1::DescriptorModelInfo& m);

}  // namespace silhouette
