#include "client/client_common.h"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <iostream>

namespace silhouette {

std::shared_ptr<grpc::Channel> Connect(const GlobalFlags& g) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(g.max_message_mb << 20);
  args.SetMaxSendMessageSize(g.max_message_mb << 20);
  // dns:///host:port with several addresses: spread requests over the replicas.
  args.SetLoadBalancingPolicyName("round_robin");
  return grpc::CreateCustomChannel(g.server, grpc::InsecureChannelCredentials(), args);
}

void SetDeadline(grpc::ClientContext& ctx, const GlobalFlags& g) {
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<int64_t>(g.timeout_s * 1000)));
}

int Fail(const grpc::Status& s) {
  std::cerr << "error: " << StatusCodeName(static_cast<StatusCode>(s.error_code())) << ": "
            << s.error_message() << "\n";
  return 2 + static_cast<int>(s.error_code());
}

int Fail(const Status& s) {
  std::cerr << "error: " << s.ToString() << "\n";
  return 1;
}

void PrintJson(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, opts);
  std::cout << out;
}

}  // namespace silhouette
