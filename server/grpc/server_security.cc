#include "server/grpc/server_security.h"

#include <fstream>
#include <sstream>

namespace silhouette {

Result<std::string> ReadFlagFile(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(flag + ": cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  if (text.str().empty()) return Status::InvalidArgument(flag + ": '" + path + "' is empty");
  return text.str();
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files) {
  if (files.cert.empty() != files.key.empty()) {
    return Status::InvalidArgument("--tls-cert and --tls-key: give both or neither");
  }
  if (files.cert.empty()) {
    if (!files.client_ca.empty()) {
      return Status::InvalidArgument("--tls-client-ca: needs --tls-cert and --tls-key");
    }
    return grpc::InsecureServerCredentials();
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string cert, ReadFlagFile(files.cert, "--tls-cert"));
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string key, ReadFlagFile(files.key, "--tls-key"));
  const std::string pem = "-----BEGIN ";
  if (cert.find(pem) == std::string::npos) {
    return Status::InvalidArgument("--tls-cert: '" + files.cert + "' is not PEM");
  }
  if (key.find(pem) == std::string::npos) {
    return Status::InvalidArgument("--tls-key: '" + files.key + "' is not PEM");
  }
  grpc::SslServerCredentialsOptions options(
      files.client_ca.empty() ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                              : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  if (!files.client_ca.empty()) {
    SILHOUETTE_ASSIGN_OR_RETURN(options.pem_root_certs,
                                ReadFlagFile(files.client_ca, "--tls-client-ca"));
    if (options.pem_root_certs.find(pem) == std::string::npos) {
      return Status::InvalidArgument("--tls-client-ca: '" + files.client_ca + "' is not PEM");
    }
  }
  options.pem_key_cert_pairs.push_back({key, cert});
  return grpc::SslServerCredentials(options);
}

Result<std::string> LoopbackOnly(const std::string& listen, bool* changed) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size()) {
    return Status::InvalidArgument("--listen: '" + listen + "' has no port (host:port)");
  }
  const std::string host = listen.substr(0, colon), port = listen.substr(colon + 1);
  const bool loopback =
      host == "127.0.0.1" || host == "localhost" || host == "[::1]" || host.rfind("127.", 0) == 0;
  *changed = !loopback;
  return loopback ? listen : "127.0.0.1:" + port;
}

}  // namespace silhouette
