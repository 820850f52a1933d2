// The server's Prometheus endpoint end to end: scraped before and after
// requests, its counters move (requests by method and code, detections by class,
// training runs) and the scrape-time gauges (models loaded, store size) are there.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;

// GET /metrics from 127.0.0.1:port; the response body, or "" on failure.
std::string Scrape(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
      char buf[4096];
      ssize_t n;
      while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<size_t>(n));
    }
  }
  ::close(fd);
  const size_t body = out.find("\r\n\r\n");
  return body == std::string::npos ? "" : out.substr(body + 4);
}

// The value of the sample whose line starts with `series` (name{labels}), or -1.
double Sample(const std::string& metrics, const std::string& series) {
  size_t at = 0;
  while ((at = metrics.find(series, at)) != std::string::npos) {
    if (at == 0 || metrics[at - 1] == '\n') {
      const size_t space = metrics.find(' ', at + series.size());
      if (space == at + series.size()) return std::stod(metrics.substr(space + 1));
    }
    at += series.size();
  }
  return -1;
}

TEST(ObservabilityE2eTest, MetricsEndpointCountsRequestsDetectionsAndTraining) {
  const fs::path dir =
      fs::temp_directory_path() / ("silhouette_metrics_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::ServerProcess server((dir / "store.db").string(), {"--metrics-listen", "127.0.0.1:0"});
  ASSERT_TRUE(server.ok()) << server.log();
  std::smatch m;
  const std::string log = server.log();
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"("metrics_port":([0-9]+))"))) << log;
  const int port = std::stoi(m[1]);
  ASSERT_GT(port, 0);

  const std::string before = Scrape(port);
  ASSERT_FALSE(before.empty());
  // The shipped class was imported at the first start: its model is loaded.
  EXPECT_EQ(Sample(before, R"(silhouette_model_loaded{class="person",version="1"})"), 1) << before;
  EXPECT_GT(Sample(before, "silhouette_store_bytes"), 0) << before;
  const std::string list_ok =
      R"(silhouette_requests_total{code="0",method="/silhouette.v1.Models/ListClasses"})";
  EXPECT_EQ(Sample(before, list_ok), -1);  // not asked yet

  const std::string server_flag = "--server " + server.address() + " ";
  ASSERT_EQ(testing::RunBuiltBinary("silhouette", server_flag + "class list").exit_code, 0);
  ASSERT_EQ(testing::RunBuiltBinary("silhouette", server_flag + "class list").exit_code, 0);
  EXPECT_NE(
      testing::RunBuiltBinary("silhouette", server_flag + "class get no-such-class").exit_code, 0);
  const std::string sample = std::string(SILHOUETTE_SOURCE_DIR) + "/samples/person_scene.pcd";
  testing::BinaryRun recognised =
      testing::RunBuiltBinary("silhouette", server_flag + "recognize '" + sample + "'", true);
  ASSERT_EQ(recognised.exit_code, 0) << recognised.out;
  testing::BinaryRun trained = testing::RunBuiltBinary(
      "silhouette", server_flag + "--timeout 300 train person --descriptor geometric_hu", true);
  ASSERT_EQ(trained.exit_code, 0) << trained.out;

  const std::string after = Scrape(port);
  EXPECT_EQ(Sample(after, list_ok), 2) << after;
  EXPECT_EQ(
      Sample(after,
             R"(silhouette_requests_total{code="5",method="/silhouette.v1.Models/GetClass"})"),
      1)
      << after;
  EXPECT_GE(Sample(after, R"(silhouette_detections_total{class="person"})"), 1) << after;
  EXPECT_EQ(Sample(after, R"(silhouette_training_runs_total{class="person",outcome="ok"})"), 1)
      << after;
  EXPECT_EQ(
      Sample(
          after,
          R"(silhouette_request_duration_seconds_count{method="/silhouette.v1.Recognition/RecognizeScan"})"),
      1)
      << after;
  EXPECT_GE(Sample(after, R"(silhouette_stage_duration_seconds_count{stage="contours"})"), 1)
      << after;
  // Training made version 2 the active one.
  EXPECT_EQ(Sample(after, R"(silhouette_model_loaded{class="person",version="2"})"), 1) << after;
  // Per class: the one recognition (not the warm-up's), its latency and last use.
  EXPECT_EQ(Sample(after, R"(silhouette_class_requests_total{class="person",pipeline="range"})"), 1)
      << after;
  EXPECT_EQ(
      Sample(after,
             R"(silhouette_class_request_duration_seconds_count{class="person",pipeline="range"})"),
      1)
      << after;
  EXPECT_GT(
      Sample(after,
             R"(silhouette_class_request_duration_seconds_sum{class="person",pipeline="range"})"),
      0)
      << after;
  EXPECT_GT(
      Sample(after,
             R"(silhouette_class_last_used_timestamp_seconds{class="person",pipeline="range"})"),
      1.7e9)
      << after;
  // Every series and label the Grafana dashboard asks for is in this scrape (a server
  // that has recognised and trained exports all of them).
  {
    const fs::path scrape = dir / "scrape.txt";
    std::ofstream(scrape) << after;
    const std::string source = SILHOUETTE_SOURCE_DIR;
    const std::string check = std::string(SILHOUETTE_PYTHON3) + " -B '" + source +
                              "/deploy/grafana/check_dashboard.py' '" + source +
                              "/deploy/grafana/silhouette.json' --metrics '" + scrape.string() +
                              "'";
    EXPECT_EQ(std::system(check.c_str()), 0) << check;
  }
  // The same through the RPC, with the model version that answered.
  auto models = v1::Models::NewStub(server.Channel());
  {
    grpc::ClientContext ctx;
    v1::GetClassStatisticsRequest req;
    v1::GetClassStatisticsResponse resp;
    ASSERT_TRUE(models->GetClassStatistics(&ctx, req, &resp).ok());
    ASSERT_EQ(resp.classes_size(), 1);
    const v1::ClassStatistics& person = resp.classes(0);
    EXPECT_EQ(person.class_name(), "person");
    EXPECT_EQ(person.pipeline(), "range");
    EXPECT_EQ(person.requests(), 1);
    EXPECT_GE(person.detections(), 1);
    EXPECT_EQ(person.detections(), static_cast<int64_t>(Sample(
                                       after, R"(silhouette_detections_total{class="person"})")));
    EXPECT_GT(person.mean_latency_ms(), 0);
    EXPECT_GE(person.max_latency_ms(), person.mean_latency_ms());
    EXPECT_EQ(person.model_version(), 1);  // recognised before the training
  }
  {
    grpc::ClientContext ctx;
    v1::GetClassStatisticsRequest req;
    req.add_names("no-such-class");
    v1::GetClassStatisticsResponse resp;
    EXPECT_EQ(models->GetClassStatistics(&ctx, req, &resp).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace silhouette
