// Prometheus metrics of the service, served on --metrics-listen by
// prometheus-cpp's pull exposer:
//   silhouette_requests_total{method, code}            counter
//   silhouette_request_duration_seconds{method}        histogram
//   silhouette_stage_duration_seconds{stage}           histogram (pipeline stages)
//   silhouette_detections_total{class}                 counter
//   silhouette_model_loaded{class, version}            gauge (1 per trained class)
//   silhouette_training_runs_total{class, outcome}     counter (ok / error)
//   silhouette_training_duration_seconds{class}        histogram
//   silhouette_store_bytes                              gauge (the store file with its WAL)
//   silhouette_class_requests_total{class, pipeline}    counter (ClassStatistics)
//   silhouette_class_request_duration_seconds{class, pipeline}  summary (count, sum)
//   silhouette_class_last_used_timestamp_seconds{class, pipeline}  gauge
// Models, store size and the per-class statistics are read when scraped (a Collectable over
// ServiceCore), so they are never stale. Thread-safe.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <memory>
#include <string>

#include "server/core/service_core.h"
#include "silhouette/core/stage_timer.h"

namespace silhouette {

class ServiceMetrics {
 public:
  // `core` (read at scrape time) must outlive this; `store_path` is the SQLite file
  // (":memory:": size 0).
  ServiceMetrics(ServiceCore* core, std::string store_path);

  void ObserveRpc(const std::string& method, int code, double seconds);
  void ObserveStages(const StageTimes& times);
  void CountDetection(const std::string& class_name);
  void ObserveTraining(const std::string& class_name, bool ok, double seconds);

  // Serves /metrics on `address` ("127.0.0.1:9464"; port 0: any free one). Returns the
  // port, or an Unavailable status when it cannot listen.
  Result<int> Serve(const std::string& address);

 private:
  class ModelsCollector;

  std::shared_ptr<prometheus::Registry> registry_;
  std::shared_ptr<ModelsCollector> models_;
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& request_seconds_;
  prometheus::Family<prometheus::Histogram>& stage_seconds_;
  prometheus::Family<prometheus::Counter>& detections_;
  prometheus::Family<prometheus::Counter>& training_runs_;
  prometheus::Family<prometheus::Histogram>& training_seconds_;
  std::unique_ptr<prometheus::Exposer> exposer_;
};

}  // namespace silhouette
