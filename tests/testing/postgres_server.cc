#include "tests/testing/postgres_server.h"

#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <thread>
#include <vector>

#include "tests/testing/child_process.h"

namespace silhouette::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The bin directory of the highest PostgreSQL version installed; "" when none.
std::string FindBinDir() {
  std::error_code ec;
  const auto has_server = [&](const fs::path& bin) {
    return fs::exists(bin / "initdb", ec) && fs::exists(bin / "postgres", ec);
  };
  if (const char* env = std::getenv("SILHOUETTE_POSTGRES_BIN"); env != nullptr && *env != '\0') {
    return has_server(env) ? env : "";
  }
  std::string best;
  long best_version = -1;
  for (const fs::directory_entry& entry : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const std::string name = entry.path().filename().string();
    char* end = nullptr;
    const long version = std::strtol(name.c_str(), &end, 10);
    if (name.empty() || *end != '\0') continue;
    const fs::path bin = entry.path() / "bin";
    if (!has_server(bin)) continue;
    if (version > best_version) best_version = version, best = bin.string();
  }
  return best;
}

std::string Tail(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr size_t kKeep = 1500;
  return text.size() > kKeep ? "..." + text.substr(text.size() - kKeep) : text;
}

// A port nothing listens on right now (the kernel's choice; a race with other programs
// is possible, so Start retries on another port when the server cannot bind).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

// Starts `args` (through runuser as `postgres` when `as_postgres`), stdout and stderr
// appended to `log`. With `die_with_parent` the child gets SIGTERM when this process
// dies: runuser passes SIGTERM on (it ignores SIGINT), and postgres shuts down on it
// once its clients are gone, which they are with the process.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log, bool as_postgres,
            bool die_with_parent) {
  std::vector<std::string> all;
  if (as_postgres) all = {"runuser", "-u", "postgres", "--"};
  all.insert(all.end(), args.begin(), args.end());
  return SpawnChild(all, log, {.append_log = true, .die_with_parent = die_with_parent});
}

// The exit code of `pid`, waiting at most `timeout`; -1 if it is still running.
int WaitFor(pid_t pid, Clock::duration timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (done < 0) return 127;  // not our child any more
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

Result<std::unique_ptr<PostgresServer>> PostgresServer::Start() {
  const std::string bin = FindBinDir();
  if (bin.empty()) {
    return Status::FailedPrecondition(
        "no PostgreSQL server binaries (initdb, postgres) under /usr/lib/postgresql/*/bin: "
        "install the Debian package postgresql (scripts/install-deps.sh --test), or set "
        "SILHOUETTE_POSTGRES_BIN");
  }
  std::string pattern = (fs::temp_directory_path() / "silhouette-pg-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    return Status::Internal("cannot create a temporary directory from " + pattern);
  }
  std::unique_ptr<PostgresServer> server(new PostgresServer(pattern, bin));
  SILHOUETTE_RETURN_IF_ERROR(server->Init());
  Status launched;
  for (int attempt = 0; attempt < 3; ++attempt) {
    launched = server->Launch(FreePort());
    if (launched.ok()) return server;
  }
  return launched;
}

Status PostgresServer::Init() {
  if (geteuid() == 0) {
    const passwd* pg = getpwnam("postgres");
    if (pg == nullptr) {
      return Status::FailedPrecondition(
          "running as root, and there is no 'postgres' user to run PostgreSQL as: install "
          "the Debian package postgresql");
    }
    if (chown(dir_.c_str(), pg->pw_uid, pg->pw_gid) != 0) {
      return Status::Internal("cannot give " + dir_ + " to the postgres user");
    }
    as_postgres_ = true;
  }
  const std::string log = dir_ + "/initdb.log";
  const pid_t pid = Spawn({bin_ + "/initdb", "-D", dir_ + "/data", "-U", "postgres", "-A", "trust",
                           "-E", "UTF8", "--no-locale", "--no-sync"},
                          log, as_postgres_, /*die_with_parent=*/false);
  if (pid < 0) return Status::Internal("cannot fork for initdb");
  const int code = WaitFor(pid, std::chrono::seconds(120));
  if (code != 0) {
    if (code < 0) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
    return Status::Internal("initdb failed (exit " + std::to_string(code) + "): " + Tail(log));
  }
  return Status::Ok();
}

Status PostgresServer::Launch(int port) {
  if (port <= 0) return Status::Internal("no free port");
  const std::string log = dir_ + "/postgres.log";
  // Flushing to disk is pointless for data that dies with the test; these make it faster.
  // Commits stay synchronous (written to the OS before they are acknowledged), so a
  // Crash() loses none; full pages are not needed since a shutdown signal never tears a
  // page write (the machine does not crash).
  child_ = Spawn({bin_ + "/postgres", "-D", dir_ + "/data", "-k", dir_, "-h", "127.0.0.1", "-p",
                  std::to_string(port), "-c", "fsync=off", "-c", "full_page_writes=off"},
                 log, as_postgres_, /*die_with_parent=*/true);
  if (child_ < 0) return Status::Internal("cannot fork for postgres");
  port_ = port;
  const std::string port_text = std::to_string(port);
  const char* keys[] = {"host", "port", "dbname", "user", "connect_timeout", nullptr};
  const char* values[] = {"127.0.0.1", port_text.c_str(), "postgres", "postgres", "2", nullptr};
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline) {
    if (PQpingParams(keys, values, 0) == PQPING_OK) return Status::Ok();
    const int code = WaitFor(child_, std::chrono::milliseconds(50));
    if (code >= 0) {
      child_ = -1;
      return Status::Internal("postgres exited (" + std::to_string(code) + ") on port " +
                              port_text + ": " + Tail(log));
    }
  }
  Stop();
  return Status::Internal("postgres did not accept connections within 30 s: " + Tail(log));
}

void PostgresServer::Stop() { Shutdown(SIGINT); }

void PostgresServer::Crash() { Shutdown(SIGQUIT); }

void PostgresServer::Shutdown(int signal) {
  if (child_ < 0) return;
  // The postmaster's own pid (under runuser, child_ is runuser's): first line of the file.
  pid_t postmaster = child_;
  std::ifstream pid_file(dir_ + "/data/postmaster.pid");
  long pid = 0;
  if (pid_file >> pid && pid > 0) postmaster = static_cast<pid_t>(pid);
  kill(postmaster, signal);  // SIGINT, not SIGTERM: a smart shutdown waits for every client
  if (WaitFor(child_, std::chrono::seconds(30)) < 0) {
    kill(postmaster, SIGKILL);
    kill(child_, SIGKILL);
    waitpid(child_, nullptr, 0);
  }
  child_ = -1;
}

Status PostgresServer::Restart() {
  if (child_ >= 0) return Status::Ok();
  return Launch(port_);
}

PostgresServer::~PostgresServer() {
  Stop();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::string PostgresServer::ConnInfo(const std::string& database) const {
  return "postgresql://postgres@127.0.0.1:" + std::to_string(port_) + "/" + database;
}

Result<std::string> PostgresServer::CreateDatabase(const std::string& name) {
  if (name.empty() || name.size() > 63 ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos) {
    return Status::InvalidArgument("database name '" + name + "': use [a-z0-9_]{1,63}");
  }
  std::unique_ptr<PGconn, void (*)(PGconn*)> conn(PQconnectdb(ConnInfo("postgres").c_str()),
                                                  PQfinish);
  if (PQstatus(conn.get()) != CONNECTION_OK) {
    return Status::Internal(std::string("connect: ") + PQerrorMessage(conn.get()));
  }
  // An identifier cannot be a bound parameter; the name was checked above. FILE_COPY:
  // copying template1's files is several times faster than PostgreSQL 15's default of
  // writing them all to the WAL (its checkpoints cost nothing with fsync off).
  const std::string sql = "CREATE DATABASE \"" + name + "\" STRATEGY FILE_COPY";
  std::unique_ptr<PGresult, void (*)(PGresult*)> result(PQexec(conn.get(), sql.c_str()), PQclear);
  if (PQresultStatus(result.get()) != PGRES_COMMAND_OK) {
    return Status::Internal(sql + ": " + PQerrorMessage(conn.get()));
  }
  return ConnInfo(name);
}

}  // namespace silhouette::testing
