// Starts the real silhouette-server binary on 127.0.0.1 with an ephemeral port and a
// given store, for end-to-end tests; stops it with SIGTERM. Asks its grpc.health.v1
// status.
#pragma once

#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"

namespace silhouette::testing {

class ServerProcess {
 public:
  // Waits (up to `timeout_s`) until the server logs that it is serving and ready (its
  // models warmed up: health SERVING). Generous: under
  // the sanitizers (CI) on a busy machine a start with a migration takes long.
  // On failure, ok() is false and log() tells why.
  ServerProcess(const std::string& store_path, const std::vector<std::string>& extra_flags,
                double timeout_s = 600);
  ~ServerProcess();

  bool ok() const { return port_ > 0; }
  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::shared_ptr<grpc::Channel> Channel() const;
  // Sends SIGTERM and waits; returns the exit status (as from waitpid) or -1.
  int Stop();
  // SIGKILL (a crash: no shutdown, no flush) and waits; returns the exit status or -1.
  int Kill();
  std::string log() const;

 private:
  int Signal(int sig);

  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
};

using ServingStatus = grpc::health::v1::HealthCheckResponse::ServingStatus;

// The health status of `service` on `server` ("": the overall one, readiness;
// "liveness"); UNKNOWN when the call fails.
ServingStatus HealthOf(const ServerProcess& server, const std::string& service);

// Seconds until both the overall health and Recognition's are `want` (polled every 20
// ms), or -1 after 120 s.
double SecondsUntilHealth(const ServerProcess& server, ServingStatus want);

}  // namespace silhouette::testing
