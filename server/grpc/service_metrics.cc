#include "server/grpc/service_metrics.h"

#include <prometheus/metric_family.h>

#include <exception>
#include <filesystem>
#include <system_error>

namespace silhouette {
namespace {

// Request and stage latencies, seconds: 0.5 ms to ~30 s (recognition is ms, training
// minutes at most).
prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  return {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 30};
}

prometheus::Histogram::BucketBoundaries TrainingBuckets() {
  return {0.1, 0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600};
}

}  // namespace

// The gauges read from the service when scraped.
class ServiceMetrics::ModelsCollector : public prometheus::Collectable {
 public:
  ModelsCollector(ServiceCore* core, std::string store_path)
      : core_(core), store_path_(std::move(store_path)) {}

  std::vector<prometheus::MetricFamily> Collect() const override {
    prometheus::MetricFamily models{"silhouette_model_loaded",
                                    "1 for each class with an active model, labelled with its "
                                    "version",
                                    prometheus::MetricType::Gauge,
                                    {}};
    Result<std::vector<ClassInfo>> classes = core_->ListClasses();
    if (classes.ok()) {
      for (const ClassInfo& c : *classes) {
        if (c.active_version == 0) continue;
        prometheus::ClientMetric m;
        m.label = {{"class", c.name}, {"version", std::to_string(c.active_version)}};
        m.gauge.value = 1;
        models.metric.push_back(std::move(m));
      }
    }
    prometheus::MetricFamily store{"silhouette_store_bytes",
                                   "Size of the SQLite store file with its write-ahead log",
                                   prometheus::MetricType::Gauge,
                                   {}};
    double bytes = 0;
    for (const char* suffix : {"", "-wal"}) {
      std::error_code ec;
      const auto size = std::filesystem::file_size(store_path_ + suffix, ec);
      if (!ec) bytes += static_cast<double>(size);
    }
    prometheus::ClientMetric m;
    m.gauge.value = bytes;
    store.metric.push_back(m);
    // Per class and pipeline, from the core's statistics.
    prometheus::MetricFamily requests{"silhouette_class_requests_total",
                                      "Recognitions that ran the class's model, by class and "
                                      "pipeline",
                                      prometheus::MetricType::Counter,
                                      {}};
    prometheus::MetricFamily latency{"silhouette_class_request_duration_seconds",
                                     "Latency of the recognitions that ran the class's model "
                                     "(count and sum), by class and pipeline",
                                     prometheus::MetricType::Summary,
                                     {}};
    prometheus::MetricFamily last_used{"silhouette_class_last_used_timestamp_seconds",
                                       "When a recognition last ran the class's model, Unix "
                                       "seconds, by class and pipeline",
                                       prometheus::MetricType::Gauge,
                                       {}};
    for (const ClassStatistics::Entry& e : core_->Statistics()) {
      const std::vector<prometheus::ClientMetric::Label> labels = {
          {"class", e.class_name}, {"pipeline", PipelineName(e.pipeline)}};
      prometheus::ClientMetric r;
      r.label = labels;
      r.counter.value = static_cast<double>(e.requests);
      requests.metric.push_back(std::move(r));
      prometheus::ClientMetric l;
      l.label = labels;
      l.summary.sample_count = static_cast<std::uint64_t>(e.requests);
      l.summary.sample_sum = e.total_seconds;
      latency.metric.push_back(std::move(l));
      prometheus::ClientMetric u;
      u.label = labels;
      u.gauge.value = static_cast<double>(e.last_used_unix_ms) / 1000;
      last_used.metric.push_back(std::move(u));
    }
    return {models, store, requests, latency, last_used};
  }

 private:
  ServiceCore* core_;
  std::string store_path_;
};

ServiceMetrics::ServiceMetrics(ServiceCore* core, std::string store_path)
    : registry_(std::make_shared<prometheus::Registry>()),
      models_(std::make_shared<ModelsCollector>(core, std::move(store_path))),
      requests_(prometheus::BuildCounter()
                    .Name("silhouette_requests_total")
                    .Help("RPCs answered, by method and gRPC status code")
                    .Register(*registry_)),
      request_seconds_(prometheus::BuildHistogram()
                           .Name("silhouette_request_duration_seconds")
                           .Help("RPC latency, by method")
                           .Register(*registry_)),
      stage_seconds_(prometheus::BuildHistogram()
                         .Name("silhouette_stage_duration_seconds")
                         .Help("Pipeline stage time per request, by stage")
                         .Register(*registry_)),
      detections_(prometheus::BuildCounter()
                      .Name("silhouette_detections_total")
                      .Help("Objects recognised, by class")
                      .Register(*registry_)),
      training_runs_(prometheus::BuildCounter()
                         .Name("silhouette_training_runs_total")
                         .Help("Training runs, by class and outcome")
                         .Register(*registry_)),
      training_seconds_(prometheus::BuildHistogram()
                            .Name("silhouette_training_duration_seconds")
                            .Help("Training run duration, by class")
                            .Register(*registry_)) {}

void ServiceMetrics::ObserveRpc(const std::string& method, int code, double seconds) {
  requests_.Add({{"method", method}, {"code", std::to_string(code)}}).Increment();
  request_seconds_.Add({{"method", method}}, LatencyBuckets()).Observe(seconds);
}

void ServiceMetrics::ObserveStages(const StageTimes& times) {
  for (const auto& [stage, ms] : times.ms) {
    stage_seconds_.Add({{"stage", stage}}, LatencyBuckets()).Observe(ms / 1000.0);
  }
}

void ServiceMetrics::CountDetection(const std::string& class_name) {
  detections_.Add({{"class", class_name}}).Increment();
}

void ServiceMetrics::ObserveTraining(const std::string& class_name, bool ok, double seconds) {
  training_runs_.Add({{"class", class_name}, {"outcome", ok ? "ok" : "error"}}).Increment();
  training_seconds_.Add({{"class", class_name}}, TrainingBuckets()).Observe(seconds);
}

Result<int> ServiceMetrics::Serve(const std::string& address) {
  try {
    exposer_ = std::make_unique<prometheus::Exposer>(address);
  } catch (const std::exception& e) {
    return Status(StatusCode::kUnavailable, "--metrics-listen " + address + ": " + e.what());
  }
  exposer_->RegisterCollectable(registry_);
  exposer_->RegisterCollectable(models_);
  const std::vector<int> ports = exposer_->GetListeningPorts();
  if (ports.empty()) {
    return Status(StatusCode::kUnavailable, "--metrics-listen " + address + ": not listening");
  }
  return ports.front();
}

}  // namespace silhouette
