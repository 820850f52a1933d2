// Starting a child process (a server under test, PostgreSQL) from a test or benchmark
// that may already run several threads.
//
// Everything that allocates happens before fork(): the child of a multi-threaded
// process may only make async-signal-safe calls until exec, because another thread may
// have held the allocator's lock at the fork and the child would wait on it forever.
// (Seen under ASan: three servers started from three threads, fopen() in a child.)
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace silhouette::testing {

struct SpawnOptions {
  // Append to the log rather than truncate it (a server restarted on one log).
  bool append_log = false;
  // The child gets SIGTERM when this process dies (prctl PR_SET_PDEATHSIG), so a
  // crashed test leaves no server behind.
  bool die_with_parent = false;
  // The child leads its own process group, so a Ctrl-C at the terminal reaches only
  // this process, which then stops the child itself.
  bool own_process_group = false;
};

// Starts args[0] (looked up in PATH when it has no '/') with `args`, stdout and stderr
// to `log_path`, stdin from /dev/null. Returns the child's pid, or -1 when the log
// cannot be opened or fork fails; a failed exec makes the child exit with 127.
pid_t SpawnChild(const std::vector<std::string>& args, const std::string& log_path,
                 const SpawnOptions& options = {});

}  // namespace silhouette::testing
