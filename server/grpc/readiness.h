// What grpc.health.v1 says of this server (Check and Watch, for the overall service ""
// and for each of its services): NOT_SERVING until the models are loaded and warmed up
// (warm_up.h), and again while the store cannot be read (a PostgreSQL server down: the
// store watcher's polls fail), SERVING when both hold. A Kubernetes readiness probe on
// it keeps traffic off a replica that cannot serve. The service `liveness` is SERVING
// from the start: the liveness probe asks it, so a replica waiting for its database is
// kept out of traffic but not restarted. Transitions are logged.
// Thread-safe.
#pragma once

#include <grpcpp/health_check_service_interface.h>

#include <mutex>
#include <optional>

namespace silhouette {

class Readiness {
 public:
  // `health`: the server's default health service (grpc::EnableDefaultHealthCheckService
  // before the server is built); it must outlive this. Publishes NOT_SERVING at once.
  explicit Readiness(grpc::HealthCheckServiceInterface* health);

  void SetWarmedUp();
  // From every poll of the store: whether it could be read.
  void SetStoreReachable(bool reachable);

 private:
  void Publish();  // REQUIRES: mu_ held

  grpc::HealthCheckServiceInterface* health_;
  std::mutex mu_;
  bool warmed_up_ = false;         // GUARDED_BY(mu_)
  bool store_reachable_ = true;    // GUARDED_BY(mu_)
  std::optional<bool> published_;  // GUARDED_BY(mu_); what health_ says
};

}  // namespace silhouette
