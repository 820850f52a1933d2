// Which memory allocator the server runs on, for its start-up log line.
//
// silhouette-server links jemalloc (Debian's libjemalloc) unless built with sanitizers
// (they bring their own allocator). Why (docs/BENCHMARKS.md, "Soak"): under the mixed
// load of bench/soak.cc glibc's malloc let the server's resident memory grow with the
// number of requests (+50 % in 150 s, with one arena +107 %), although the live heap
// stayed flat: the few-MB blocks of each request left free memory glibc did not reuse
// or return. jemalloc, with its purging in background threads, keeps it flat at the
// same throughput and latency. Operators can tune it with the MALLOC_CONF environment
// variable, which is read after the defaults set in allocator.cc.
#pragma once

#include <string>

namespace silhouette {

// "jemalloc <version>" when jemalloc serves malloc, "system" otherwise.
std::string AllocatorName();

}  // namespace silhouette
