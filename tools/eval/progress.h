// Progress lines of the evaluations, printed whole from any worker thread. Thread-safe.
#pragma once

#include <mutex>
#include <ostream>
#include <string>

namespace silhouette::eval {

class Progress {
 public:
  // `out` may be null (nothing is printed); it must outlive this object.
  explicit Progress(std::ostream* out) : out_(out) {}

  // Writes `text` and a newline, flushed, as one line.
  void Line(const std::string& text) {
    if (out_ == nullptr) return;
    std::lock_guard<std::mutex> lock(mutex_);
    *out_ << text << std::endl;
  }

 private:
  std::ostream* out_;
  std::mutex mutex_;  // guards *out_
};

}  // namespace silhouette::eval
