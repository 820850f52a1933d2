#include "server/core/store_watcher.h"

#include <spdlog/spdlog.h>

#include "server/core/json_log.h"

namespace silhouette {

StoreWatcher::StoreWatcher(ServiceCore* core, std::chrono::milliseconds period,
                           std::function<void(const Status&)> on_poll)
    : core_(core), period_(period), on_poll_(std::move(on_poll)), thread_([this] { Run(); }) {}

StoreWatcher::~StoreWatcher() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void StoreWatcher::Run() {
  bool failing = false;
  std::unique_lock<std::mutex> lock(mu_);
  while (!wake_.wait_for(lock, period_, [this] { return stop_; })) {
    lock.unlock();
    const Status status = core_->RefreshIfChanged();
    if (!status.ok() && !failing) {
      spdlog::error("\"event\":\"store_refresh_failed\",\"error\":\"{}\"",
                    JsonEscape(status.ToString()));
    } else if (status.ok() && failing) {
      spdlog::info("\"event\":\"store_refresh_recovered\"");
    }
    failing = !status.ok();
    if (on_poll_) on_poll_(status);
    lock.lock();
  }
}

}  // namespace silhouette
