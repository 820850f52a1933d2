// A bounded queue between a ROS subscription and the thread that calls the service:
// when it is full, the oldest item makes room for the newest (a robot acts on its latest
// scan; an older one is stale once a newer has come). Never grows past its capacity, and
// says when it dropped, so the node can count. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace silhouette {

template <typename T>
class DropOldestQueue {
 public:
  // capacity >= 1 (a smaller one is taken as 1).
  explicit DropOldestQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // Adds `item`; true when the oldest item was dropped to make room. After Close(),
  // the item is dropped (true).
  bool Push(T item) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (closed_) return true;
      if (items_.size() == capacity_) {
        items_.pop_front();
        dropped = true;
      }
      items_.push_back(std::move(item));
    }
    ready_.notify_one();
    return dropped;
  }

  // The oldest item, waiting for one; nullopt once closed (items still queued then are
  // not handed out: the node is shutting down).
  std::optional<T> Pop() {
    std::unique_lock<std::mutex> lock(mu_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (closed_) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }

  // Wakes every Pop() with nullopt.
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closed_ = true;
      items_.clear();
    }
    ready_.notify_all();
  }

  size_t capacity() const { return capacity_; }

 private:
  const size_t capacity_;
  std::mutex mu_;
  std::condition_variable ready_;
  std::deque<T> items_;
  bool closed_ = false;
};

}  // namespace silhouette
