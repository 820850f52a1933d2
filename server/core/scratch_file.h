// A private file for one operation on a whole store file (backup, restore, export,
// import): a name in a folder that no other call uses, its SQLite side files included,
// removed when the ScratchFile goes out of scope. Not copyable; one per operation.
#pragma once

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

namespace silhouette {

class ScratchFile {
 public:
  // A name in `dir` (empty: the system's temp folder); `what` goes into the name.
  ScratchFile(const std::string& dir, const char* what) {
    static std::atomic<uint64_t> counter{0};
    const std::filesystem::path base =
        dir.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(dir);
    path_ = (base / ("silhouette-" + std::string(what) + "-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + ".db"))
                .string();
  }
  ~ScratchFile() {
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::remove(path_ + suffix, ec);
    }
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace silhouette
