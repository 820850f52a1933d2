#include "tests/e2e/server_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "tests/testing/child_process.h"

namespace silhouette::testing {

ServerProcess::ServerProcess(const std::string& store_path,
                             const std::vector<std::string>& extra_flags, double timeout_s) {
  // In the temp folder, not beside the store: the store may be a PostgreSQL URI.
  log_path_ =
      (std::filesystem::temp_directory_path() /
       ("silhouette-server-" + std::to_string(::getpid()) + "-" +
        std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".log"))
          .string();
  std::vector<std::string> args = {std::string(SILHOUETTE_BIN_DIR) + "/silhouette-server",
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--store",
                                   store_path,
                                   "--threads",
                                   "4"};
  args.insert(args.end(), extra_flags.begin(), extra_flags.end());
  pid_ = SpawnChild(args, log_path_);
  if (pid_ < 0) return;  // port() stays 0: the caller's check reports it
  const std::regex serving(R"("event":"serving".*"port":([0-9]+))");
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    std::smatch m;
    const std::string text = log();
    // Listening, and ready: its models warmed up, health SERVING.
    if (std::regex_search(text, m, serving) &&
        text.find("\"event\":\"ready\"") != std::string::npos) {
      port_ = std::stoi(m[1]);
      return;
    }
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

ServerProcess::~ServerProcess() {
  Stop();
  std::remove(log_path_.c_str());
}

std::shared_ptr<grpc::Channel> ServerProcess::Channel() const {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  args.SetMaxSendMessageSize(256 << 20);
  return grpc::CreateCustomChannel(address(), grpc::InsecureChannelCredentials(), args);
}

int ServerProcess::Stop() { return Signal(SIGTERM); }

int ServerProcess::Kill() { return Signal(SIGKILL); }

int ServerProcess::Signal(int sig) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, sig);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  port_ = 0;
  return status;
}

std::string ServerProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ServingStatus HealthOf(const ServerProcess& server, const std::string& service) {
  auto health = grpc::health::v1::Health::NewStub(server.Channel());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  if (!health->Check(&ctx, req, &resp).ok()) return grpc::health::v1::HealthCheckResponse::UNKNOWN;
  return resp.status();
}

double SecondsUntilHealth(const ServerProcess& server, ServingStatus want) {
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    if (HealthOf(server, "") == want && HealthOf(server, "silhouette.v1.Recognition") == want) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

}  // namespace silhouette::testing
