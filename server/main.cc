// silhouette-server: the gRPC recognition service over an embedded SQLite model store.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "model_store/model_store.h"
#include "server/allocator.h"
#include "server/core/seed_class.h"
#include "server/core/service_core.h"
#include "server/core/store_watcher.h"
#include "server/grpc/grpc_services.h"
#include "server/grpc/readiness.h"
#include "server/grpc/request_log.h"
#include "server/grpc/server_security.h"

namespace {

struct Flags {
  std::string listen = "127.0.0.1:50051";
  std::string store = "data/silhouette.db";
  int threads = 0;
  int max_message_mb = 64;
  std::string log_level = "info";
  // The shipped person model (build tree: models/person.class; the container installs it
  // under /usr/local/share/silhouette).
  std::string seed_class = SILHOUETTE_DEFAULT_SEED_CLASS;
  bool no_seed_class = false;
  silhouette::TlsFiles tls;
  std::string tokens_file;
  int max_concurrent = silhouette::CallGate::Params().max_in_flight;
  double default_deadline_s = silhouette::CallGate::Params().default_deadline_s;
  int64_t max_scan_points = silhouette::ConvertLimits().max_points;
  int64_t max_image_pixels = silhouette::ConvertLimits().max_image_pixels;
  int max_examples = silhouette::FrontEndLimits().max_examples_per_request;
  std::string metrics_listen;
  std::string replica_id;  // empty: the host name
  int store_poll_ms = 250;
  int keep_versions = silhouette::ServiceCore::Params().keep_versions;
  bool candidate_unions = silhouette::CandidateGenerator::Params().unions;
  bool wall_labels = silhouette::WallLabeller::Params().enabled;
  double min_contour_area_px = silhouette::ContourExtractor::Params().min_area_px;
  double target_fp_rate = silhouette::CombinedCalibrationParams().target_fp_rate;
  bool augment = silhouette::ContourAugmentationParams().enabled;
};

void ConfigureLogging(const std::string& level) {
  // One JSON object per line; messages below are written as JSON members.
  spdlog::set_pattern(R"({"ts":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l",%v})",
                      spdlog::pattern_time_type::utc);
  spdlog::set_level(spdlog::level::from_str(level));
}

// The host name: unique among replicas in their own pods or machines, and the same
// after a restart (ServiceCore::Params::replica_id).
std::string DefaultReplicaId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0') return "silhouette";
  return host;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  CLI::App app{"silhouette-server: contour-based object recognition in range scans (gRPC)"};
  app.add_option("--listen", flags.listen, "Address to serve on (host:port)")
      ->capture_default_str();
  app.add_option("--store", flags.store,
                 "Model store: a SQLite file (created if missing), or a PostgreSQL URI "
                 "postgresql://user:password@host:port/db shared by replicas")
      ->capture_default_str();
  app.add_option("--threads", flags.threads, "Request threads (0 = one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  app.add_option("--max-message-mb", flags.max_message_mb,
                 "Largest request/response message in MiB (bigger scans: RecognizeScanStream)")
      ->capture_default_str()
      ->check(CLI::Range(1, 2047));
  app.add_option("--log-level", flags.log_level, "trace, debug, info, warn, error")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--seed-class", flags.seed_class,
                 "Class file imported when the store has no class (the shipped person model)")
      ->capture_default_str();
  app.add_flag("--no-seed-class", flags.no_seed_class,
               "Start with an empty store: import no class on the first start");
  app.add_option("--tls-cert", flags.tls.cert, "PEM certificate chain: serve TLS (with --tls-key)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", flags.tls.key, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-client-ca", flags.tls.client_ca,
                 "PEM CA: require client certificates it signed (mutual TLS)")
      ->check(CLI::ExistingFile);
  app.add_option("--tokens-file", flags.tokens_file,
                 "Bearer tokens, one '<token> <scope>[,<scope>]' per line (scopes: recognize, "
                 "admin); without it the server listens on loopback only")
      ->check(CLI::ExistingFile);
  app.add_option("--max-concurrent-requests", flags.max_concurrent,
                 "Calls served at once; one more gets RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--default-deadline-s", flags.default_deadline_s,
                 "Seconds a call without a client deadline may run (0: no limit)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--max-scan-points", flags.max_scan_points, "Largest scan accepted, points")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 32));
  app.add_option("--max-image-pixels", flags.max_image_pixels,
                 "Largest stereo image accepted, pixels")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 30));
  app.add_option(
      "--metrics-listen", flags.metrics_listen,
      "Serve Prometheus metrics on this address (host:port, port 0: any); off when empty");
  app.add_option("--max-examples-per-upload", flags.max_examples,
                 "Most examples in one AddExamples / AddStereoExamples call")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_flag("--candidate-unions,!--no-candidate-unions", flags.candidate_unions,
               "Classify unions of contours connected in 3D beside single contours (off: the "
               "paper's single contours)");
  app.add_flag("--wall-labels,!--no-wall-labels", flags.wall_labels,
               "Label walls (vertical planes >= 1.5 x 1.5 m) and leave them out of the range "
               "image like the floor (off: they are objects, as for a class of large flat "
               "things); training and recognition alike");
  app.add_option("--min-contour-area-px", flags.min_contour_area_px,
                 "Least contour area (px at 4 px/deg, scaled to each range image) that becomes "
                 "a candidate; training and recognition alike. The default suits persons "
                 "within about 6 m of a 3DLS-like scanner; a spinning lidar with persons to "
                 "15 m wants 60 (the lidar evaluation's)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100000.0));
  app.add_flag("--augment,!--no-augment", flags.augment,
               "Train each positive's variants (mirrored, cut from below and above) beside it");
  app.add_option("--target-fp-rate", flags.target_fp_rate,
                 "Default false-positive rate per candidate a training calibrates its decision "
                 "threshold for (0: the paper's margin 0)")
      ->check(CLI::Range(0.0, 0.999));
  app.add_option("--replica-id", flags.replica_id,
                 "Name this server holds training leases under among replicas sharing a store; "
                 "give each of several servers on one host its own (default: the host name)");
  app.add_option("--store-poll-ms", flags.store_poll_ms,
                 "Check the store for changes made by other replicas this often, ms (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0, 3600000));
  app.add_option("--keep-versions", flags.keep_versions,
                 "Model versions kept per class after each training: the newest ones, and the "
                 "active one besides when it is older (roll back with `silhouette class activate`)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  CLI11_PARSE(app, argc, argv);
  ConfigureLogging(flags.log_level);

  // Block the shutdown signals in every thread; one thread waits for them below.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  using namespace silhouette;
  // A SQLite file, or a PostgreSQL URI shared by replicas.
  const bool postgres = IsPostgresLocation(flags.store);
  const std::string store_for_logs = LocationForLogs(flags.store);
  const std::filesystem::path store_path(postgres ? "" : flags.store);
  if (!postgres && flags.store != ":memory:" && store_path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(store_path.parent_path(), ec);
  }
  Result<std::unique_ptr<ModelStore>> store = OpenModelStore(flags.store);
  if (!store.ok()) {
    spdlog::critical("\"event\":\"store_open_failed\",\"error\":\"{}\"",
                     JsonEscape(store.status().ToString()));
    return 1;
  }
  ServiceCore::Params core_params;
  core_params.detector.candidates.unions = flags.candidate_unions;
  core_params.labeller.candidates.unions = flags.candidate_unions;
  core_params.detector.segment.walls.enabled = flags.wall_labels;
  core_params.labeller.segment.walls.enabled = flags.wall_labels;
  core_params.detector.segment.contours.min_area_px = flags.min_contour_area_px;
  core_params.labeller.segment.contours.min_area_px = flags.min_contour_area_px;
  core_params.calibration.target_fp_rate = flags.target_fp_rate;
  core_params.augmentation.enabled = flags.augment;
  core_params.keep_versions = flags.keep_versions;
  core_params.replica_id = flags.replica_id.empty() ? DefaultReplicaId() : flags.replica_id;
  ServiceCore core(std::move(store).value(), core_params);
  if (Status s = core.LoadModels(); !s.ok()) {
    spdlog::critical("\"event\":\"model_load_failed\",\"error\":\"{}\"", JsonEscape(s.ToString()));
    return 1;
  }
  if (!flags.no_seed_class) {
    // A missing or unreadable file costs the first start its class, not the service.
    if (Status s = ImportSeedClassIfEmpty(core, flags.seed_class); !s.ok()) {
      spdlog::error("\"event\":\"seed_class_failed\",\"error\":\"{}\"", JsonEscape(s.ToString()));
    }
  }

  // Exposure: TLS from the flags; without tokens, loopback only.
  Result<std::shared_ptr<grpc::ServerCredentials>> credentials = MakeServerCredentials(flags.tls);
  if (!credentials.ok()) {
    spdlog::critical("\"event\":\"tls_failed\",\"error\":\"{}\"",
                     JsonEscape(credentials.status().ToString()));
    return 1;
  }
  std::shared_ptr<const TokenTable> tokens;
  if (!flags.tokens_file.empty()) {
    Result<TokenTable> table = TokenTable::Load(flags.tokens_file);
    if (!table.ok()) {
      spdlog::critical("\"event\":\"tokens_failed\",\"error\":\"{}\"",
                       JsonEscape(table.status().ToString()));
      return 1;
    }
    tokens = std::make_shared<const TokenTable>(std::move(table).value());
  } else {
    bool changed = false;
    Result<std::string> loopback = LoopbackOnly(flags.listen, &changed);
    if (!loopback.ok()) {
      spdlog::critical("\"event\":\"listen_failed\",\"error\":\"{}\"",
                       JsonEscape(loopback.status().ToString()));
      return 1;
    }
    spdlog::warn(
        "\"event\":\"no_authentication\",\"message\":\"no --tokens-file: every call is "
        "admitted, so the server listens on loopback only\",\"requested\":\"{}\","
        "\"address\":\"{}\"",
        JsonEscape(flags.listen), JsonEscape(*loopback));
    flags.listen = *loopback;
  }
  CallGate gate(CallGate::Params{.max_in_flight = flags.max_concurrent,
                                 .default_deadline_s = flags.default_deadline_s},
                tokens);

  FrontEndLimits limits;
  limits.scan.max_points = flags.max_scan_points;
  limits.scan.max_image_pixels = flags.max_image_pixels;
  limits.max_examples_per_request = flags.max_examples;
  // Backups and restores are staged beside the store (same file system, same space).
  // (PostgreSQL: the system's temp folder; its stores have no backup RPC.)
  if (!postgres && flags.store != ":memory:") {
    limits.scratch_dir = store_path.parent_path().string();
  }
  ServiceMetrics metrics(&core, postgres ? "" : flags.store);
  int metrics_port = 0;
  if (!flags.metrics_listen.empty()) {
    Result<int> served = metrics.Serve(flags.metrics_listen);
    if (!served.ok()) {
      spdlog::critical("\"event\":\"metrics_failed\",\"error\":\"{}\"",
                       JsonEscape(served.status().ToString()));
      return 1;
    }
    metrics_port = *served;
  }
  RecognitionService recognition(&core, limits, &gate, &metrics);
  ModelsService models(&core, limits, &gate, &metrics);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(flags.listen, *credentials, &port);
  builder.RegisterService(&recognition);
  builder.RegisterService(&models);
  builder.SetMaxReceiveMessageSize(flags.max_message_mb << 20);
  builder.SetMaxSendMessageSize(flags.max_message_mb << 20);
  const int threads = flags.threads > 0
                          ? flags.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // gRPC's sync server runs each in-flight call on its own thread; beyond the quota a
  // call is refused with RESOURCE_EXHAUSTED at once. Leave room for clients that
  // pipeline a few calls each; the cores are shared by --threads pollers.
  // Above the gate's limit, so that the gate refuses first with its own message; gRPC
  // refuses beyond the quota in any case (health checks also take threads).
  grpc::ResourceQuota quota("silhouette");
  quota.SetMaxThreads(std::max(16, flags.max_concurrent + 2 * threads + 8));
  builder.SetResourceQuota(quota);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, threads);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(MakeRequestLogInterceptor(&metrics));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    spdlog::critical("\"event\":\"listen_failed\",\"address\":\"{}\"", JsonEscape(flags.listen));
    return 1;
  }
  spdlog::info(
      "\"event\":\"serving\",\"address\":\"{}\",\"port\":{},\"store\":\"{}\",\"threads\":{},"
      "\"tls\":\"{}\",\"tokens\":{},\"max_concurrent_requests\":{},\"metrics_port\":{},"
      "\"replica_id\":\"{}\",\"allocator\":\"{}\"",
      JsonEscape(flags.listen), port, JsonEscape(store_for_logs), threads,
      flags.tls.cert.empty()        ? "off"
      : flags.tls.client_ca.empty() ? "tls"
                                    : "mutual",
      tokens ? tokens->size() : 0, flags.max_concurrent, metrics_port,
      JsonEscape(core_params.replica_id), JsonEscape(AllocatorName()));

  // NOT_SERVING until the models are warmed up, and while the store cannot be read.
  Readiness readiness(server->GetHealthCheckService());
  // Other replicas (or processes) sharing the store: serve what they train. Each poll
  // also tells whether the store can be read (--store-poll-ms 0: never asked).
  std::optional<StoreWatcher> watcher;
  if (flags.store_poll_ms > 0) {
    watcher.emplace(
        &core, std::chrono::milliseconds(flags.store_poll_ms),
        [&readiness](const Status& polled) { readiness.SetStoreReachable(polled.ok()); });
  }
  std::thread warm_up([&core, &readiness] {
    const auto started = std::chrono::steady_clock::now();
    Result<int> warmed = core.WarmUp();
    if (!warmed.ok()) {
      // A model that cannot run: the replica stays NOT_SERVING, so no traffic reaches it.
      spdlog::error("\"event\":\"warm_up_failed\",\"error\":\"{}\"",
                    JsonEscape(warmed.status().ToString()));
      return;
    }
    spdlog::info(
        "\"event\":\"warmed_up\",\"models\":{},\"ms\":{:.1f}", *warmed,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count());
    readiness.SetWarmedUp();
  });

  std::thread waiter([&]() {
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("\"event\":\"shutdown\",\"signal\":{}", sig);
    // Let running requests finish for up to 5 s, then cancel them.
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  });
  server->Wait();
  waiter.join();
  warm_up.join();
  spdlog::info("\"event\":\"stopped\"");
  return 0;
}
