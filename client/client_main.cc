// silhouette: command-line client of the silhouette recognition service. The global
// flags and the dispatch to each group of commands: the range-scan commands
// (range_commands.h), class, store and stereo commands, and `health` here.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "client/class_commands.h"
#include "client/client_common.h"
#include "client/range_commands.h"
#include "client/stereo_commands.h"
#include "client/store_commands.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace {

using namespace silhouette;

// grpc.health.v1 Check of `service` (empty: the overall status, readiness); exit 0 when
// SERVING, 1 otherwise.
int CheckHealth(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel,
                const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  grpc::Status s = stub->Check(&ctx, req, &resp);
  if (!s.ok()) return Fail(s);
  if (g.json) {
    PrintJson(resp);
  } else {
    std::printf("%s\n",
                grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status()).c_str());
  }
  return resp.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  GlobalFlags g;
  CLI::App app{"silhouette: client of the silhouette recognition service"};
  app.require_subcommand(1);
  app.add_option("--server", g.server, "Server address (host:port, or dns:///name:port)")
      ->capture_default_str();
  app.add_flag("--json", g.json, "Print responses as JSON");
  app.add_option("--timeout", g.timeout_s, "Deadline of each call in seconds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-message-mb", g.max_message_mb,
                 "Largest message in MiB; bigger scans are streamed")
      ->capture_default_str()
      ->check(CLI::Range(1, 2047));

  auto* health = app.add_subcommand("health", "Ask the server whether it is serving");
  std::string health_service;
  health->add_option("--service", health_service,
                     "A service to ask about (default: the overall status, readiness); "
                     "`liveness`: whether the process answers at all");
  // recognize, examples add, train (range_commands.h); class ... (class_commands.h);
  // store backup|restore (store_commands.h); stereo add|recognize (stereo_commands.h).
  RangeCommands range(app);
  ClassCommands classes(app);
  StoreCommands store(app);
  StereoCommands stereo(app);

  app.add_option("--tls-ca", g.tls_ca, "PEM CA of the server's certificate: connect with TLS")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", g.tls_cert, "PEM client certificate (mutual TLS; with --tls-key)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", g.tls_key, "PEM private key of --tls-cert")->check(CLI::ExistingFile);
  app.add_option("--token", g.token, "Bearer token for a server with --tokens-file")
      ->envname("SILHOUETTE_TOKEN");

  CLI11_PARSE(app, argc, argv);
  Result<std::shared_ptr<grpc::Channel>> connected = Connect(g);
  if (!connected.ok()) return Fail(connected.status());
  const std::shared_ptr<grpc::Channel> channel = *connected;
  if (*health) return CheckHealth(g, channel, health_service);
  if (range.chosen()) return range.Run(g, channel);
  if (classes.chosen()) return classes.Run(g, channel);
  if (store.chosen()) return store.Run(g, channel);
  if (stereo.chosen()) return stereo.Run(g, channel);
  return 0;
}
