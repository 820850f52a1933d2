#include "silhouette/core/stage_timer.h"

namespace silhouette {

void StageTimes::Add(const std::string& stage, double milliseconds) {
  for (auto& [name, value] : ms) {
    if (name == stage) {
      value += milliseconds;
      return;
    }
  }
  ms.emplace_back(stage, milliseconds);
}

double StageTimes::Get(const std::string& stage) const {
  for (const auto& [name, value] : ms) {
    if (name == stage) return value;
  }
  return 0.0;
}

double StageTimes::Total() const {
  double total = 0.0;
  for (const auto& entry : ms) total += entry.second;
  return total;
}

void ScopedStageTimer::Stop() {
  if (stopped_) return;
  stopped_ = true;
  if (times_ == nullptr) return;
  const auto elapsed = std::chrono::steady_clock::now() - start_;
  times_->Add(stage_, std::chrono::duration<double, std::milli>(elapsed).count());
}

}  // namespace silhouette
