#include "client/client_common.h"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace silhouette {

namespace {

Result<std::string> ReadPem(const std::string& path, const char* flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(std::string(flag) + ": cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Result<std::shared_ptr<grpc::Channel>> Connect(const GlobalFlags& g) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(g.max_message_mb << 20);
  args.SetMaxSendMessageSize(g.max_message_mb << 20);
  // dns:///host:port with several addresses: spread requests over the replicas.
  args.SetLoadBalancingPolicyName("round_robin");
  if (g.tls_cert.empty() != g.tls_key.empty()) {
    return Status::InvalidArgument("--tls-cert and --tls-key: give both or neither");
  }
  if (g.tls_ca.empty()) {
    if (!g.tls_cert.empty()) return Status::InvalidArgument("--tls-cert: needs --tls-ca");
    return grpc::CreateCustomChannel(g.server, grpc::InsecureChannelCredentials(), args);
  }
  grpc::SslCredentialsOptions ssl;
  SILHOUETTE_ASSIGN_OR_RETURN(ssl.pem_root_certs, ReadPem(g.tls_ca, "--tls-ca"));
  if (!g.tls_cert.empty()) {
    SILHOUETTE_ASSIGN_OR_RETURN(ssl.pem_cert_chain, ReadPem(g.tls_cert, "--tls-cert"));
    SILHOUETTE_ASSIGN_OR_RETURN(ssl.pem_private_key, ReadPem(g.tls_key, "--tls-key"));
  }
  return grpc::CreateCustomChannel(g.server, grpc::SslCredentials(ssl), args);
}

void PrepareCall(grpc::ClientContext& ctx, const GlobalFlags& g) {
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<int64_t>(g.timeout_s * 1000)));
  if (!g.token.empty()) ctx.AddMetadata("authorization", "Bearer " + g.token);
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

void PrintDescriptorModel(const v1::DescriptorModelInfo& m) {
  std::printf(
      "    %-12s kernel %-10s C %-7g gamma %-8.4g threshold %-8.4f cv_auc %.4f cv_acc %.4f "
      "(+%d/-%d, %d dims)\n",
      m.descriptor_name().c_str(), m.kernel().c_str(), m.c(), m.gamma(), m.threshold(), m.cv_auc(),
      m.cv_accuracy(), m.positives(), m.negatives(), m.eigenspace_dimensions());
}

}  // namespace silhouette
