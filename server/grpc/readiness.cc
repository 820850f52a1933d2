#include "server/grpc/readiness.h"

#include <spdlog/spdlog.h>

namespace silhouette {
namespace {

// The services a probe may name, beside the overall "".
constexpr const char* kServices[] = {"silhouette.v1.Recognition", "silhouette.v1.Models"};
// Whether the process answers at all, whatever its readiness.
constexpr const char* kLiveness = "liveness";

}  // namespace

Readiness::Readiness(grpc::HealthCheckServiceInterface* health) : health_(health) {
  health_->SetServingStatus(kLiveness, true);
  std::lock_guard<std::mutex> lock(mu_);
  Publish();
}

void Readiness::SetWarmedUp() {
  std::lock_guard<std::mutex> lock(mu_);
  warmed_up_ = true;
  Publish();
}

void Readiness::SetStoreReachable(bool reachable) {
  std::lock_guard<std::mutex> lock(mu_);
  store_reachable_ = reachable;
  Publish();
}

void Readiness::Publish() {
  const bool serving = warmed_up_ && store_reachable_;
  if (published_ == serving) return;
  // By name: the nameless SetServingStatus(bool) would set `liveness` too.
  health_->SetServingStatus("", serving);
  for (const char* service : kServices) health_->SetServingStatus(service, serving);
  const bool first = !published_.has_value();
  published_ = serving;
  if (first && !serving) return;  // starting: NOT_SERVING until warmed up, nothing to say
  if (serving) {
    spdlog::info("\"event\":\"ready\",\"health\":\"SERVING\"");
  } else {
    spdlog::warn(
        "\"event\":\"not_ready\",\"health\":\"NOT_SERVING\",\"warmed_up\":{},"
        "\"store_reachable\":{}",
        warmed_up_, store_reachable_);
  }
}

}  // namespace silhouette
