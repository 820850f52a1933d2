// Wall-clock timing of pipeline stages, reported to clients per request.
// Not thread-safe: one StageTimer per request.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace silhouette {

// Milliseconds spent in each named stage, in the order the stages ran. A stage run
// several times (one per view) accumulates under one name.
struct StageTimes {
  std::vector<std::pair<std::string, double>> ms;
  void Add(const std::string& stage, double milliseconds);
  double Get(const std::string& stage) const;  // 0 when absent
  double Total() const;
};

// Measures from construction to Stop() (or destruction) and adds to `times` under
// `stage`. `times` may be null (then nothing is recorded).
class ScopedStageTimer {
 public:
  ScopedStageTimer(StageTimes* times, std::string stage)
      : times_(times), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~ScopedStageTimer() { Stop(); }
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;
  void Stop();

 private:
  StageTimes* times_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  bool stopped_ = false;
};

}  // namespace silhouette
