// Keeps what a server serves in step with a store that other replicas write to
// (scale-out): a thread that calls ServiceCore::RefreshIfChanged every `period`, so a
// model trained through any replica is served by this one within about one period.
// Polling the store's change generation is one indexed read per period; it works the
// same for SQLite files shared by processes and for PostgreSQL.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "server/core/service_core.h"

namespace silhouette {

class StoreWatcher {
 public:
  // Starts polling at once. `core` must outlive the watcher. A failed refresh is logged
  // (once until it succeeds again) and retried at the next period; what is served stays.
  // `on_poll` (may be empty) hears every poll's outcome, on the watcher's thread: the
  // server's readiness follows whether the store can be read.
  StoreWatcher(ServiceCore* core, std::chrono::milliseconds period,
               std::function<void(const Status&)> on_poll = {});
  // Stops the thread; waits for a refresh under way.
  ~StoreWatcher();
  StoreWatcher(const StoreWatcher&) = delete;
  StoreWatcher& operator=(const StoreWatcher&) = delete;

 private:
  void Run();

  ServiceCore* core_;
  const std::chrono::milliseconds period_;
  const std::function<void(const Status&)> on_poll_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool stop_ = false;  // GUARDED_BY(mu_)
  std::thread thread_;
};

}  // namespace silhouette
