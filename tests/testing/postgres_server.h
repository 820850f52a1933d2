// A throw-away PostgreSQL server for tests: `initdb` into a fresh temporary directory,
// `postgres` listening on 127.0.0.1 at a free port (its Unix socket in the same
// directory; trust authentication for the superuser `postgres`; fsync off, since the
// data dies with the test and the machine does not crash under it), databases created on
// demand. The destructor stops the server and removes the directory.
//
// The binaries come from /usr/lib/postgresql/<version>/bin (the highest version there;
// $SILHOUETTE_POSTGRES_BIN names another directory). initdb and postgres refuse to run
// as root: under root (tests in CI) the directory is given to the `postgres` system user
// (made by Debian's postgresql package) and both run through `runuser -u postgres --`.
// Should the test process die without its destructor, the server is told to shut down
// too (PR_SET_PDEATHSIG), so no server outlives its test (the directory is left then).
// Not thread-safe: one thread starts, uses and stops a server.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>

#include "silhouette/core/result.h"

namespace silhouette::testing {

class PostgresServer {
 public:
  // Starts a server and waits (up to 30 s) until it accepts connections.
  // FailedPrecondition saying what to install when there are no PostgreSQL binaries (or,
  // under root, no `postgres` user); Internal with the end of the server's log when
  // initdb or the server fails.
  static Result<std::unique_ptr<PostgresServer>> Start();

  ~PostgresServer();  // Stop(), then removes the directory
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  // Creates the database `name` (lower-case letters, digits and '_', at most 63) and
  // returns its conninfo.
  Result<std::string> CreateDatabase(const std::string& name);
  // "postgresql://postgres@127.0.0.1:<port>/<database>"
  std::string ConnInfo(const std::string& database) const;
  int port() const { return port_; }

  // Fast shutdown (SIGINT: open connections are cut) and waits for the server to exit;
  // SIGKILL after 30 s. Does nothing once stopped.
  void Stop();
  // A crash: immediate shutdown (SIGQUIT: every server process quits at once, with no
  // checkpoint and transactions in flight cut off) and waits as Stop() does. Restart()
  // recovers from the WAL, which holds every acknowledged commit (commits are
  // synchronous: with fsync off that costs a write, not a flush).
  void Crash();
  // Starts a stopped server again, on its port and data, and waits as Start() does.
  // Does nothing while it runs.
  Status Restart();

 private:
  PostgresServer(std::string dir, std::string bin) : dir_(std::move(dir)), bin_(std::move(bin)) {}
  Status Init();
  Status Launch(int port);
  void Shutdown(int signal);

  std::string dir_;           // the temporary directory: data/, the socket, logs
  std::string bin_;           // the directory holding initdb and postgres
  bool as_postgres_ = false;  // running as root: through runuser
  int port_ = 0;
  pid_t child_ = -1;  // postgres, or runuser running it; -1 when stopped
};

}  // namespace silhouette::testing
