#include "tests/testing/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

namespace silhouette::testing {

pid_t SpawnChild(const std::vector<std::string>& args, const std::string& log_path,
                 const SpawnOptions& options) {
  if (args.empty()) return -1;
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (options.append_log ? O_APPEND : O_TRUNC);
  const int out = open(log_path.c_str(), flags, 0644);
  if (out < 0) return -1;
  const int in = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) {  // the parent (or fork failed: -1)
    close(out);
    if (in >= 0) close(in);
    return pid;
  }
  // The child: only async-signal-safe calls until exec.
  if (options.die_with_parent) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl
  }
  if (options.own_process_group) setpgid(0, 0);
  dup2(out, STDOUT_FILENO);
  dup2(out, STDERR_FILENO);
  if (in >= 0) dup2(in, STDIN_FILENO);
  execvp(argv[0], argv.data());
  _exit(127);
}

}  // namespace silhouette::testing
