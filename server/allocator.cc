#include "server/allocator.h"

#ifdef SILHOUETTE_WITH_JEMALLOC
#include <jemalloc/jemalloc.h>

// jemalloc reads this at its first allocation. background_thread: freed memory is
// returned to the system (after jemalloc's default 10 s of disuse, so a request's
// buffers are reused by the next ones without page faults) by jemalloc's own threads,
// not inside request threads, whose latency it would otherwise add to.
const char* malloc_conf = "background_thread:true";
#endif

namespace silhouette {

std::string AllocatorName() {
#ifdef SILHOUETTE_WITH_JEMALLOC
  const char* version = nullptr;
  size_t size = sizeof(version);
  if (mallctl("version", &version, &size, nullptr, 0) == 0 && version != nullptr) {
    return std::string("jemalloc ") + version;
  }
  return "jemalloc";
#else
  return "system";
#endif
}

}  // namespace silhouette
