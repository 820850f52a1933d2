// What silhouette_node adds to a recognition, on loopback: an organized 361 x 500 cloud
// (samples/person_scene.pcd) from publishing to its Detection3DArray arriving, against
// the same cloud sent straight to RecognizeScan from this process; then a publisher at
// a fixed rate (20 Hz) for a while, with the node's counters (answered, dropped from the
// queue, lost before it). Starts its own roscore, silhouette-server (the shipped person
// class, a fresh store) and silhouette_node (queue_size 1).
//
// Usage: ros_node_latency [--requests N=100] [--rate-hz 20] [--rate-seconds 10]
#include <grpcpp/grpcpp.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <silhouette_msgs/Detection3DArray.h>
#include <silhouette_msgs/NodeStats.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/ros/ros_harness.h"
#include "tests/ros/ros_test_fixtures.h"

namespace {

using namespace silhouette;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

int Run(int requests, double rate_hz, double rate_seconds) {
  const fs::path dir =
      fs::temp_directory_path() / ("silhouette_ros_bench_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string error;
  const pid_t roscore = testing::StartRosMaster(dir, "ros_node_latency", &error);
  if (roscore <= 0) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  int rc = 0;
  {
    testing::ServerProcess server((dir / "store.db").string(), {});
    if (!server.ok()) {
      std::fprintf(stderr, "server: %s\n", server.log().c_str());
      return 1;
    }
    const v1::PointCloud cloud = testing::SampleCloud(&error);
    if (cloud.height() == 0) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    const std::string ns = "/bench";
    const pid_t node = testing::StartNode(dir, ns, server.address(), 1);
    testing::Collector<silhouette_msgs::Detection3DArray> detections(ns + "/detections");
    testing::Collector<silhouette_msgs::NodeStats> stats(ns + "/silhouette_node/stats");
    ros::NodeHandle nh;
    ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>(ns + "/cloud", 100);
    if (!testing::WaitForSubscriber(pub)) {
      std::fprintf(stderr, "silhouette_node did not subscribe:\n%s\n",
                   testing::ReadFile(dir / "node.log").c_str());
      return 1;
    }
    auto stub = v1::Recognition::NewStub(server.Channel());
    uint32_t next_stamp = 1;
    // Publish one cloud and wait for its answer; the time from publish to arrival (and,
    // in node_call_ms, the node's own timing of its RecognizeScan call).
    std::vector<double> node_call_ms;
    auto through_node = [&]() -> double {
      const ros::Time stamp(1700000000 + next_stamp++, 0);
      sensor_msgs::PointCloud2 msg = testing::RosCloud(cloud, stamp);
      const auto start = Clock::now();
      pub.publish(msg);
      silhouette_msgs::Detection3DArray answer;
      if (!detections.WaitFor([&](const auto& m) { return m.header.stamp == stamp; }, &answer,
                              60)) {
        return -1;
      }
      const double ms = Ms(Clock::now() - start);
      node_call_ms.push_back(answer.call_ms);
      return ms;
    };
    auto direct = [&]() -> double {
      v1::RecognizeScanRequest req;
      *req.mutable_scan() = cloud;
      v1::RecognizeScanResponse resp;
      grpc::ClientContext ctx;
      const auto start = Clock::now();
      if (!stub->RecognizeScan(&ctx, req, &resp).ok()) return -1;
      return Ms(Clock::now() - start);
    };
    for (int i = 0; i < 5; ++i) {  // warm-up: connections, the server's first calls
      direct();
      through_node();
    }
    node_call_ms.clear();
    std::vector<double> node_ms, direct_ms;
    for (int i = 0; i < requests; ++i) {
      const double d = direct(), n = through_node();
      if (d < 0 || n < 0) {
        std::fprintf(stderr, "a call failed; node log:\n%s\n",
                     testing::ReadFile(dir / "node.log").c_str());
        rc = 1;
        break;
      }
      direct_ms.push_back(d);
      node_ms.push_back(n);
    }
    std::printf("| path (%d calls, one at a time) | p50 ms | p90 ms |\n|---|---|---|\n", requests);
    std::printf("| RecognizeScan from this process (C++ gRPC) | %.1f | %.1f |\n",
                Percentile(direct_ms, 0.5), Percentile(direct_ms, 0.9));
    std::printf("| publish PointCloud2 -> Detection3DArray received | %.1f | %.1f |\n",
                Percentile(node_ms, 0.5), Percentile(node_ms, 0.9));
    std::printf("| (the node's RecognizeScan call, as it timed it) | %.1f | %.1f |\n",
                Percentile(node_call_ms, 0.5), Percentile(node_call_ms, 0.9));
    std::printf("node p50 - RecognizeScan p50: %+.1f ms\n\n",
                Percentile(node_ms, 0.5) - Percentile(direct_ms, 0.5));

    // A publisher at rate_hz: how much is answered, how much is dropped, nothing piles up.
    const size_t answered_before = detections.messages().size();
    const uint32_t first_stamp = next_stamp;
    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    const auto t0 = Clock::now();
    int sent = 0;
    std::vector<Clock::time_point> sent_at;
    while (Ms(Clock::now() - t0) < rate_seconds * 1000) {
      sent_at.push_back(Clock::now());
      pub.publish(testing::RosCloud(cloud, ros::Time(1700000000 + next_stamp++, 0)));
      ++sent;
      std::this_thread::sleep_until(t0 +
                                    std::chrono::duration_cast<Clock::duration>(period * sent));
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const std::vector<silhouette_msgs::Detection3DArray> all = detections.messages();
    std::vector<double> rate_ms;
    for (size_t i = answered_before; i < all.size(); ++i) {
      const uint32_t k = all[i].header.stamp.sec - 1700000000 - first_stamp;
      if (all[i].header.stamp.sec >= 1700000000 + first_stamp && k < sent_at.size()) {
        rate_ms.push_back(all[i].call_ms);
      }
    }
    const std::vector<silhouette_msgs::NodeStats> s = stats.messages();
    const silhouette_msgs::NodeStats last = s.empty() ? silhouette_msgs::NodeStats() : s.back();
    std::printf(
        "at %.0f Hz for %.0f s: %d published, %zu answered (%.1f Hz), node counters: "
        "received %llu, published %llu, dropped %llu, lost %llu, queue_size %u; "
        "call p50 %.1f ms\n",
        rate_hz, rate_seconds, sent, rate_ms.size(),
        static_cast<double>(rate_ms.size()) / rate_seconds,
        static_cast<unsigned long long>(last.received),
        static_cast<unsigned long long>(last.published),
        static_cast<unsigned long long>(last.dropped), static_cast<unsigned long long>(last.lost),
        last.queue_size, Percentile(rate_ms, 0.5));
    testing::Interrupt(node);
  }
  spinner.stop();
  ros::shutdown();
  testing::Interrupt(roscore);
  fs::remove_all(dir);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  int requests = 100;
  double rate_hz = 20, rate_seconds = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--requests")) {
      requests = std::atoi(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--rate-hz")) {
      rate_hz = std::atof(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--rate-seconds")) {
      rate_seconds = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: %s [--requests N] [--rate-hz HZ] [--rate-seconds S]\n", argv[0]);
      return 2;
    }
  }
  if (requests < 1 || !(rate_hz > 0) || !(rate_seconds > 0)) {
    std::fprintf(stderr, "--requests, --rate-hz and --rate-seconds must be positive\n");
    return 2;
  }
  return Run(requests, rate_hz, rate_seconds);
}
