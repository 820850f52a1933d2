// silhouette-load: a load client for RecognizeScan over loopback. Optionally sets up
// classes first (person, box, cylinder from generated scans), then sends the same
// 361 x 500 scan from N concurrent clients for a bounded number of requests and reports
// p50 / p99 latency and requests per second. Bounded in count and time; loopback only.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "bench/load_setup.h"
#include "proto/convert.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

using namespace silhouette;

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051";
  int concurrency = 4, requests = 400, warmup = 10;
  bool setup = false;
  std::string scan_file;
  CLI::App app{"silhouette-load: RecognizeScan load client (loopback)"};
  app.add_option("--server", server, "host:port, or ipv4:A:P,A:P,... for several replicas")
      ->capture_default_str();
  app.add_option("--concurrency", concurrency, "Concurrent clients")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--requests", requests, "Measured requests in total")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--warmup", warmup, "Unmeasured requests first")->capture_default_str();
  app.add_flag("--setup", setup, "Create and train classes person, box, cylinder first");
  app.add_option("--scan", scan_file,
                 "Send this scan file (.pcd .ply .3d .bin) instead of a demo room")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(64 << 20);
  args.SetMaxReceiveMessageSize(64 << 20);
  // Several servers ("ipv4:127.0.0.1:P1,127.0.0.1:P2", or a DNS name with several
  // addresses): each call goes to the next one.
  args.SetLoadBalancingPolicyName("round_robin");
  auto channel = grpc::CreateCustomChannel(server, grpc::InsecureChannelCredentials(), args);
  auto models = v1::Models::NewStub(channel);
  if (setup) {
    for (const char* c : {"person", "box", "cylinder"}) {
      if (!bench::AddClass(models.get(), c, 12, 5000)) return 1;
    }
  }

  // The measured scan: a demo room not used for training, or the file given (as a cloud,
  // as the CLI sends it).
  v1::RecognizeScanRequest req;
  if (!scan_file.empty()) {
    Result<Scan> scan = ReadScanFile(scan_file);
    if (!scan.ok()) {
      std::fprintf(stderr, "error: %s\n", scan.status().ToString().c_str());
      return 1;
    }
    ScanToProto(*scan, req.mutable_scan());
  } else {
    const DemoScene scene = MakeDemoScene(0, 777);
    Result<SyntheticScan> scan = SyntheticScanner({}).Capture(scene.scene, scene.scanner_pose, 1);
    if (!scan.ok()) return 1;
    ScanToProto(scan->scan, req.mutable_scan());
  }

  std::atomic<int> next{0}, errors{0};
  std::vector<double> latencies(requests);
  auto worker = [&]() {
    auto stub = v1::Recognition::NewStub(channel);
    for (int i; (i = next++) < requests;) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
      v1::RecognizeScanResponse resp;
      const auto t0 = std::chrono::steady_clock::now();
      grpc::Status s = stub->RecognizeScan(&ctx, req, &resp);
      latencies[i] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!s.ok()) ++errors;
    }
  };
  {
    auto stub = v1::Recognition::NewStub(channel);
    for (int w = 0; w < warmup; ++w) {
      grpc::ClientContext ctx;
      v1::RecognizeScanResponse resp;
      grpc::Status s = stub->RecognizeScan(&ctx, req, &resp);
      if (!s.ok()) {
        std::fprintf(stderr, "warm-up request failed: %s\n", s.error_message().c_str());
        return 1;
      }
    }
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < concurrency; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) {
    return latencies[std::min<size_t>(latencies.size() - 1, p * latencies.size())];
  };
  std::printf("requests %d  concurrency %d  errors %d  scan %dx%d (%zu bytes)\n", requests,
              concurrency, errors.load(), req.scan().width(), req.scan().height(),
              req.ByteSizeLong());
  std::printf("p50 %.2f ms  p90 %.2f ms  p99 %.2f ms  max %.2f ms  throughput %.1f scans/s\n",
              pct(0.5), pct(0.9), pct(0.99), latencies.back(), requests / seconds);
  return errors.load() == 0 ? 0 : 1;
}
