// How the server is exposed: TLS or mutual TLS on the gRPC port, and the
// loopback-only rule for a server without bearer tokens. Pure functions of the flags.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "silhouette/core/result.h"

namespace silhouette {

struct TlsFiles {
  std::string cert, key;  // PEM: the server's certificate chain and private key
  std::string client_ca;  // PEM: when set, clients must present a certificate it signed
};

// Insecure credentials when no file is given; TLS with cert and key; mutual TLS when
// client_ca is set too. InvalidArgument naming the flag for a half-given pair, a client
// CA without a certificate, or a file that cannot be read or is not PEM.
Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files);

// `listen` ("host:port", "[::1]:port") with its host replaced by 127.0.0.1 when it is
// not a loopback host already; `changed` says whether it was. InvalidArgument for an
// address without a port.
Result<std::string> LoopbackOnly(const std::string& listen, bool* changed);

// The text of a file; InvalidArgument naming `flag` when it cannot be read or is empty.
Result<std::string> ReadFlagFile(const std::string& path, const std::string& flag);

}  // namespace silhouette
