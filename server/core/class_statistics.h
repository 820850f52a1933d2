// How each class's models are used: recognitions that ran them, their detections, the
// latency of those recognitions, when a class was last asked for and the model version
// that answered. Recorded by the service core for every client recognition (the warm-up's
// are not counted), read by the statistics RPC and the metrics at scrape time; kept in
// memory from the server's start. Thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace silhouette {

class ClassStatistics {
 public:
  enum class Pipeline { kRange, kStereo };

  struct Entry {
    std::string class_name;
    Pipeline pipeline = Pipeline::kRange;
    int64_t requests = 0;                       // recognitions that ran the class's model
    int64_t detections = 0;                     // of the class, over those
    double total_seconds = 0, max_seconds = 0;  // their latency
    int64_t last_used_unix_ms = 0;
    int64_t model_version = 0;  // of the last recognition (stereo: 0, unversioned)
  };

  // A recognition over `pipeline` that ran `models` (class name, model version) in
  // `seconds` and detected `detections` (class names, once per detection).
  void Record(Pipeline pipeline, const std::vector<std::pair<std::string, int64_t>>& models,
              const std::vector<std::string>& detections, double seconds);
  // A deleted class starts from nothing if it comes back.
  void Forget(const std::string& class_name);
  // By class name, range before stereo.
  std::vector<Entry> Snapshot() const;

 private:
  mutable std::mutex mu_;
  std::map<std::pair<std::string, Pipeline>, Entry> entries_;  // GUARDED_BY(mu_)
};

const char* PipelineName(ClassStatistics::Pipeline pipeline);  // "range", "stereo"

}  // namespace silhouette
