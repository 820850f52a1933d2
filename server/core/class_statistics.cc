#include "server/core/class_statistics.h"

#include <algorithm>
#include <chrono>

namespace silhouette {

void ClassStatistics::Record(Pipeline pipeline,
                             const std::vector<std::pair<std::string, int64_t>>& models,
                             const std::vector<std::string>& detections, double seconds) {
  using namespace std::chrono;
  const int64_t now = duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [name, version] : models) {
    Entry& e = entries_[{name, pipeline}];
    e.class_name = name;
    e.pipeline = pipeline;
    ++e.requests;
    e.total_seconds += seconds;
    e.max_seconds = std::max(e.max_seconds, seconds);
    e.last_used_unix_ms = now;
    e.model_version = version;
  }
  for (const std::string& name : detections) {
    auto it = entries_.find({name, pipeline});
    if (it != entries_.end()) ++it->second.detections;
  }
}

void ClassStatistics::Forget(const std::string& class_name) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase({class_name, Pipeline::kRange});
  entries_.erase({class_name, Pipeline::kStereo});
}

std::vector<ClassStatistics::Entry> ClassStatistics::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<Entry> out;
  out.reserve(entries_.size());
  for (const auto& [key, entry] : entries_) out.push_back(entry);
  return out;
}

const char* PipelineName(ClassStatistics::Pipeline pipeline) {
  return pipeline == ClassStatistics::Pipeline::kRange ? "range" : "stereo";
}

}  // namespace silhouette
