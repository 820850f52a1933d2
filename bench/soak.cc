// silhouette-soak: a soak benchmark of silhouette-server (not in CI).
//
// What it measures: whether the server stays healthy under a long mixed load on
// loopback: failed requests (target 0), RecognizeScan latency (p50 / p99) window by
// window, and the server's resident memory over time (VmRSS of /proc/PID/status; target
// flat).
//
// How: it starts build/bin/silhouette-server itself (--server-bin; by default the one
// beside this program) on 127.0.0.1 with an ephemeral port, --no-seed-class and a fresh
// store in a temporary directory, or attaches to --server ADDR (memory read from
// --server-pid PID when given). It sets up its own classes rather than the demo seed:
// person, box and cylinder from 12 generated scans each, exactly as `silhouette-load
// --setup` does (bench/load_setup.h), so its latencies compare with that benchmark's,
// plus two stereo classes from the tests' drawn pairs (tests/testing/stereo_fixtures.h)
// and a class "churn" (person scans of other rooms). Then, for --duration-s, --clients
// threads (each its own connection, like robots) send a mix chosen at random per call:
// RecognizeScan of one of four unseen 361 x 500 scans (~80 %), RecognizeStereo of an
// unseen drawn 640 x 480 pair (--stereo-percent, 5 %), ListClasses (5 %), GetClass (10 %).
// Meanwhile a trainer thread, every --train-every-s (first at half of it), uploads 3 more
// scans to "churn" with AddExamples and trains it, so that a new model is swapped in
// under load; every 5th cycle it deletes and re-creates "churn" first, so the class
// (and its training time) stays bounded instead of growing for the whole run.
//
// Every --report-every-s it prints one line per window: elapsed time, calls by method,
// errors by status code, p50 / p99 of the successful RecognizeScan calls of the window,
// the server's VmRSS at the window's end (with the mean and the largest of its
// once-a-second samples, and RssAnon / RssFile at the end) and its thread count; --csv
// FILE writes the same rows. At the end: totals, overall p50 / p99, the mean RSS of the
// first, second and last window and the maximum, and a verdict: PASS when no call
// failed and the mean RSS of the last window is at most --rss-bound-pct (10 %) above
// that of the second. The first window is left out of the memory comparison: it holds
// the warm-up (the allocator's arenas and caches of each gRPC thread fill up;
// server/allocator.h).
//
// Exit status: 0 PASS; 1 when any call failed, setup failed or the server died or did
// not stop cleanly; 2 when only the memory bound was exceeded.
#include <grpc/grpc.h>
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/load_setup.h"
#include "proto/convert.h"
#include "proto/stereo_convert.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/testing/child_process.h"
#include "tests/testing/stereo_fixtures.h"

namespace {

using namespace silhouette;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// ---------------------------------------------------------------------------
// What is counted

enum Method {
  kRecognizeScan,
  kRecognizeStereo,
  kListClasses,
  kGetClass,
  kCreateClass,
  kDeleteClass,
  kAddExamples,
  kTrainClass,
  kNumMethods
};
constexpr std::array<const char*, kNumMethods> kMethodNames = {"scan",   "stereo", "list", "get",
                                                               "create", "delete", "add",  "train"};

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "CODE_OUT_OF_RANGE";
  }
}

// The calls of one report window. `errors` also holds failures that are not a call's
// status (the server process exited): under their own names.
struct Window {
  std::array<int64_t, kNumMethods> calls{};
  std::map<std::string, int64_t> errors;
  std::vector<double> scan_ms;  // successful RecognizeScan calls
  int64_t models_trained = 0;

  int64_t TotalCalls() const {
    int64_t n = 0;
    for (int64_t c : calls) n += c;
    return n;
  }
  int64_t TotalErrors() const {
    int64_t n = 0;
    for (const auto& [code, c] : errors) n += c;
    return n;
  }
};

// Thread-safe: the clients record, the main thread takes each window.
class Recorder {
 public:
  explicit Recorder(Clock::time_point start) : start_(start) {}

  void Record(Method method, const grpc::Status& status, double ms) {
    std::lock_guard lock(mu_);
    ++window_.calls[method];
    if (status.ok()) {
      if (method == kRecognizeScan) window_.scan_ms.push_back(ms);
      if (method == kTrainClass) ++window_.models_trained;
      return;
    }
    ++window_.errors[CodeName(status.error_code())];
    if (++logged_ <= kMaxLogged) {
      std::fprintf(stderr, "[%7.1f s] %s failed: %s: %s\n", Seconds(Clock::now() - start_),
                   kMethodNames[method], CodeName(status.error_code()),
                   status.error_message().c_str());
    }
  }
  void RecordFailure(const std::string& what) {
    std::lock_guard lock(mu_);
    ++window_.errors[what];
  }
  Window Take() {
    std::lock_guard lock(mu_);
    Window w = std::move(window_);
    window_ = Window{};
    return w;
  }

 private:
  static constexpr int kMaxLogged = 20;  // failures written to stderr as they happen
  const Clock::time_point start_;
  std::mutex mu_;
  Window window_;
  int logged_ = 0;
};

// Nearest rank of a sorted sample; 0 when empty.
double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  return sorted[std::min<size_t>(sorted.size() - 1, static_cast<size_t>(p * sorted.size()))];
}

// ---------------------------------------------------------------------------
// The server process

struct ProcStatus {
  int64_t rss_kb = -1;   // VmRSS; -1 when unreadable
  int64_t anon_kb = -1;  // RssAnon: the heap, stacks (what a leak grows)
  int64_t file_kb = -1;  // RssFile: mapped files (libraries, the store if mmapped)
  int threads = -1;
};

ProcStatus ReadProcStatus(pid_t pid) {
  ProcStatus st;
  if (pid <= 0) return st;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) st.rss_kb = std::stoll(line.substr(6));
    if (line.rfind("RssAnon:", 0) == 0) st.anon_kb = std::stoll(line.substr(8));
    if (line.rfind("RssFile:", 0) == 0) st.file_kb = std::stoll(line.substr(8));
    if (line.rfind("Threads:", 0) == 0) st.threads = std::stoi(line.substr(8));
  }
  return st;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A silhouette-server this program started, in its own process group (a Ctrl-C in the
// terminal reaches only the soak, which then stops the server with SIGTERM).
class ServerChild {
 public:
  // Waits up to `timeout_s` for the log line "event":"serving" with the port.
  bool Start(const std::string& binary, const std::vector<std::string>& flags,
             const std::string& log_path, double timeout_s) {
    log_path_ = log_path;
    std::vector<std::string> args = {binary};
    args.insert(args.end(), flags.begin(), flags.end());
    pid_ = testing::SpawnChild(args, log_path, {.own_process_group = true});
    if (pid_ < 0) return false;
    const std::regex serving(R"("event":"serving".*"port":([0-9]+))");
    const auto deadline = Clock::now() + std::chrono::milliseconds(int64_t(timeout_s * 1000));
    while (Clock::now() < deadline) {
      std::smatch m;
      const std::string text = ReadFile(log_path_);
      if (std::regex_search(text, m, serving)) {
        port_ = std::stoi(m[1]);
        return true;
      }
      if (!Alive()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  // False once the process has exited (its status is kept).
  bool Alive() {
    if (pid_ <= 0) return false;
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }

  // SIGTERM and wait; true when it exited with status 0 (now or before).
  bool Stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, &status_, 0);
      pid_ = -1;
    }
    return WIFEXITED(status_) && WEXITSTATUS(status_) == 0;
  }

  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  int status() const { return status_; }
  const std::string& log_path() const { return log_path_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int status_ = -1;
  std::string log_path_;
};

// ---------------------------------------------------------------------------
// The load

constexpr double kCallDeadlineS = 60;    // recognition and class calls
constexpr double kTrainDeadlineS = 600;  // one training of "churn"
constexpr int kChurnScansPerCycle = 3;
constexpr int kChurnResetEvery = 5;  // cycles; the class holds 3 .. 15 scans
constexpr char kChurnClass[] = "churn";
const std::vector<std::string> kRangeClasses = {"person", "box", "cylinder"};
const std::vector<std::string> kStereoClasses = {"stereo_small", "stereo_large"};

void SetDeadline(grpc::ClientContext* ctx, double seconds) {
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000)));
}

// Runs `call` with a fresh context and the deadline, records its status and time.
grpc::Status Timed(Recorder* rec, Method method, double deadline_s,
                   const std::function<grpc::Status(grpc::ClientContext*)>& call) {
  grpc::ClientContext ctx;
  SetDeadline(&ctx, deadline_s);
  const auto t0 = Clock::now();
  grpc::Status s = call(&ctx);
  rec->Record(method, s, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  return s;
}

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(64 << 20);
  args.SetMaxReceiveMessageSize(64 << 20);
  // A connection of its own per channel (gRPC shares subchannels between equal
  // channels otherwise): each client thread is one robot.
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

// The drawn pair as a robot sends it: PNGs and the rig as OpenCV's stereoRectify file.
v1::StereoPair WireStereoPair(const StereoPair& pair) {
  v1::StereoPair out;
  ColorImageToProto(pair.left, out.mutable_left());
  ColorImageToProto(pair.right, out.mutable_right());
  out.mutable_calibration()->set_opencv_yaml(testing::OpenCvRigYaml(pair.calibration));
  return out;
}

struct Load {
  std::vector<v1::RecognizeScanRequest> scans;
  v1::RecognizeStereoRequest stereo;
  std::vector<v1::AddExamplesRequest> churn_pool;
};

struct Mix {
  int stereo_percent = 5;
  int list_percent = 5;
  int get_percent = 10;
};

void ClientLoop(int id, const std::string& address, const Load& load, const Mix& mix, Recorder* rec,
                const std::atomic<bool>& stop) {
  auto channel = MakeChannel(address);
  auto recognition = v1::Recognition::NewStub(channel);
  auto models = v1::Models::NewStub(channel);
  std::mt19937_64 rng(1000 + id);
  std::uniform_int_distribution<int> percent(0, 99);
  std::vector<std::string> get_names = kRangeClasses;
  get_names.insert(get_names.end(), kStereoClasses.begin(), kStereoClasses.end());
  while (!stop) {
    const int r = percent(rng);
    if (r < mix.stereo_percent) {
      v1::RecognizeStereoResponse resp;
      Timed(rec, kRecognizeStereo, kCallDeadlineS, [&](grpc::ClientContext* ctx) {
        return recognition->RecognizeStereo(ctx, load.stereo, &resp);
      });
    } else if (r < mix.stereo_percent + mix.list_percent) {
      v1::ListClassesRequest req;
      v1::ListClassesResponse resp;
      Timed(rec, kListClasses, kCallDeadlineS,
            [&](grpc::ClientContext* ctx) { return models->ListClasses(ctx, req, &resp); });
    } else if (r < mix.stereo_percent + mix.list_percent + mix.get_percent) {
      v1::GetClassRequest req;
      req.set_name(get_names[rng() % get_names.size()]);
      v1::ClassInfo resp;
      Timed(rec, kGetClass, kCallDeadlineS,
            [&](grpc::ClientContext* ctx) { return models->GetClass(ctx, req, &resp); });
    } else {
      const v1::RecognizeScanRequest& req = load.scans[rng() % load.scans.size()];
      v1::RecognizeScanResponse resp;
      Timed(rec, kRecognizeScan, kCallDeadlineS,
            [&](grpc::ClientContext* ctx) { return recognition->RecognizeScan(ctx, req, &resp); });
    }
  }
}

// One cycle of the trainer: (every kChurnResetEvery-th) delete and re-create "churn",
// upload the next kChurnScansPerCycle scans of the pool, train.
void ChurnCycle(int cycle, v1::Models::Stub* models, const Load& load, Recorder* rec) {
  if (cycle % kChurnResetEvery == 0) {
    v1::DeleteClassRequest del;
    del.set_name(kChurnClass);
    v1::DeleteClassResponse del_resp;
    Timed(rec, kDeleteClass, kCallDeadlineS,
          [&](grpc::ClientContext* ctx) { return models->DeleteClass(ctx, del, &del_resp); });
    v1::CreateClassRequest create;
    create.set_name(kChurnClass);
    v1::ClassInfo info;
    Timed(rec, kCreateClass, kCallDeadlineS,
          [&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, create, &info); });
  }
  const int first = (cycle % kChurnResetEvery) * kChurnScansPerCycle;
  for (int j = 0; j < kChurnScansPerCycle; ++j) {
    const v1::AddExamplesRequest& req = load.churn_pool[(first + j) % load.churn_pool.size()];
    v1::AddExamplesResponse resp;
    Timed(rec, kAddExamples, kCallDeadlineS,
          [&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, req, &resp); });
  }
  const auto t0 = Clock::now();
  grpc::Status s = bench::TrainClass(models, kChurnClass, kTrainDeadlineS);
  rec->Record(kTrainClass, s, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
}

void TrainerLoop(const std::string& address, const Load& load, double every_s,
                 Clock::time_point start, Recorder* rec, const std::atomic<bool>& stop) {
  auto models = v1::Models::NewStub(MakeChannel(address));
  for (int cycle = 0;; ++cycle) {
    const auto due = start + std::chrono::milliseconds(int64_t((cycle + 0.5) * every_s * 1000));
    while (!stop && Clock::now() < due) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (stop) return;
    ChurnCycle(cycle, models.get(), load, rec);
  }
}

// ---------------------------------------------------------------------------
// Set-up before the clock starts

bool Check(const grpc::Status& s, const std::string& what) {
  if (!s.ok()) {
    std::fprintf(stderr, "setup: %s: %s: %s\n", what.c_str(), CodeName(s.error_code()),
                 s.error_message().c_str());
  }
  return s.ok();
}

// Classes, the measured requests and the churn pool; false (said why) on failure.
bool SetUp(const std::string& address, Load* load) {
  auto channel = MakeChannel(address);
  auto models = v1::Models::NewStub(channel);
  auto recognition = v1::Recognition::NewStub(channel);
  auto call = [](const std::function<grpc::Status(grpc::ClientContext*)>& f) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, kTrainDeadlineS);
    return f(&ctx);
  };
  for (const std::string& c : kRangeClasses) {
    if (!bench::AddClass(models.get(), c, 12, 5000)) return false;
  }

  // Stereo: the two drawn red squares of tests/e2e/stereo_e2e_test.cc, one labelled pair
  // each; the test pair is the large one, nearer and dimmer.
  const testing::DrawnStereoScene small =
      testing::DrawStereoScene(testing::SquareOutline(0.15), 0.8, testing::kDrawnRed, 4);
  const testing::DrawnStereoScene large =
      testing::DrawStereoScene(testing::SquareOutline(0.4), 1.6, testing::kDrawnRed, 5);
  const testing::DrawnStereoScene test =
      testing::DrawStereoScene(testing::SquareOutline(0.4), 1.3, testing::kDrawnRed, 6, 0.8);
  for (size_t i = 0; i < kStereoClasses.size(); ++i) {
    v1::CreateClassRequest create;
    create.set_name(kStereoClasses[i]);
    v1::ClassInfo info;
    grpc::Status s =
        call([&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, create, &info); });
    if (s.error_code() != grpc::StatusCode::ALREADY_EXISTS && !Check(s, "create stereo class")) {
      return false;
    }
    const testing::DrawnStereoScene& scene = i == 0 ? small : large;
    v1::AddStereoExamplesRequest req;
    req.set_class_name(kStereoClasses[i]);
    v1::StereoExample* ex = req.add_examples();
    *ex->mutable_pair() = WireStereoPair(scene.pair);
    GrayImageToProto(scene.mask, ex->mutable_mask());
    v1::AddStereoExamplesResponse resp;
    if (!Check(call([&](grpc::ClientContext* ctx) {
                 return models->AddStereoExamples(ctx, req, &resp);
               }),
               "add stereo example")) {
      return false;
    }
    std::printf("class %-12s 1 stereo pair  D %.3f m\n", kStereoClasses[i].c_str(),
                resp.class_scale_m());
  }
  *load->stereo.mutable_pair() = WireStereoPair(test.pair);

  // The churn pool: person scans of other rooms, each tried once here so that a scan the
  // server refuses (marked person not one contour) is not counted as a soak error.
  v1::DeleteClassRequest del;
  del.set_name(kChurnClass);
  v1::DeleteClassResponse del_resp;
  grpc::Status s =
      call([&](grpc::ClientContext* ctx) { return models->DeleteClass(ctx, del, &del_resp); });
  if (s.error_code() != grpc::StatusCode::NOT_FOUND && !Check(s, "delete churn")) return false;
  v1::CreateClassRequest create;
  create.set_name(kChurnClass);
  v1::ClassInfo info;
  if (!Check(
          call([&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, create, &info); }),
          "create churn")) {
    return false;
  }
  const int wanted = kChurnScansPerCycle * kChurnResetEvery;
  int refused = 0;
  for (int i = 0; i < 4 * wanted && static_cast<int>(load->churn_pool.size()) < wanted; ++i) {
    std::optional<v1::AddExamplesRequest> req =
        bench::MarkedDemoScanExample(kChurnClass, kDemoClassName, i, 9000);
    if (!req) continue;
    v1::AddExamplesResponse resp;
    if (call([&](grpc::ClientContext* ctx) {
          return models->AddExamples(ctx, *req, &resp);
        }).ok()) {
      load->churn_pool.push_back(std::move(*req));
    } else {
      ++refused;
    }
  }
  if (load->churn_pool.empty()) {
    std::fprintf(stderr, "setup: no churn scan was accepted\n");
    return false;
  }
  v1::TrainResult result;
  if (!Check(bench::TrainClass(models.get(), kChurnClass, kTrainDeadlineS, &result),
             "train churn")) {
    return false;
  }
  std::printf("class %-12s %zu scans (%d refused)  trained  cv_auc %.4f\n", kChurnClass,
              load->churn_pool.size(), refused, result.cv_auc());

  // The measured scans: four demo rooms not used for training.
  for (int i = 0; i < 4; ++i) {
    const DemoScene scene = MakeDemoScene(i, 777);
    Result<SyntheticScan> scan = SyntheticScanner({}).Capture(scene.scene, scene.scanner_pose, 1);
    if (!scan.ok()) {
      std::fprintf(stderr, "setup: scan %d: %s\n", i, scan.status().ToString().c_str());
      return false;
    }
    v1::RecognizeScanRequest req;
    ScanToProto(scan->scan, req.mutable_scan());
    load->scans.push_back(std::move(req));
  }
  // Warm-up: each request once; they must succeed.
  for (const auto& req : load->scans) {
    v1::RecognizeScanResponse resp;
    if (!Check(call([&](grpc::ClientContext* ctx) {
                 return recognition->RecognizeScan(ctx, req, &resp);
               }),
               "warm-up RecognizeScan")) {
      return false;
    }
    std::printf("scan %dx%d (%zu bytes): %d detections%s%s\n", req.scan().width(),
                req.scan().height(), req.ByteSizeLong(), resp.detections_size(),
                resp.detections_size() > 0 ? ", best " : "",
                resp.detections_size() > 0 ? resp.detections(0).class_name().c_str() : "");
  }
  v1::RecognizeStereoResponse stereo;
  if (!Check(call([&](grpc::ClientContext* ctx) {
               return recognition->RecognizeStereo(ctx, load->stereo, &stereo);
             }),
             "warm-up RecognizeStereo")) {
    return false;
  }
  std::printf("stereo pair (%zu bytes): answer \"%s\"\n", load->stereo.ByteSizeLong(),
              stereo.class_name().c_str());
  return true;
}

// ---------------------------------------------------------------------------
// Reporting

struct Row {
  int index = 0;
  double elapsed_s = 0, span_s = 0;
  Window w;
  double p50 = 0, p99 = 0;
  ProcStatus end;
  int64_t rss_max_kb = -1;
  int64_t rss_mean_kb = -1;  // of the once-a-second samples and the end
};

std::string Mb(int64_t kb) {
  if (kb < 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", kb / 1024.0);
  return buf;
}

std::string ErrorsText(const std::map<std::string, int64_t>& errors) {
  int64_t total = 0;
  std::string by_code;
  for (const auto& [code, n] : errors) {
    total += n;
    by_code += (by_code.empty() ? "" : ", ") + code + " " + std::to_string(n);
  }
  return std::to_string(total) + (by_code.empty() ? "" : " (" + by_code + ")");
}

void PrintRow(const Row& r) {
  std::string calls;
  for (int m = 0; m < kNumMethods; ++m) {
    if (r.w.calls[m] == 0) continue;
    calls += (calls.empty() ? "" : " ") + std::string(kMethodNames[m]) + " " +
             std::to_string(r.w.calls[m]);
  }
  std::printf(
      "[%6.1f s] calls %6lld (%s)  errors %s  scan p50 %.1f p99 %.1f ms  rss %s MB (mean %s, "
      "max %s; anon %s, file %s)  threads %d  trained %lld\n",
      r.elapsed_s, static_cast<long long>(r.w.TotalCalls()), calls.c_str(),
      ErrorsText(r.w.errors).c_str(), r.p50, r.p99, Mb(r.end.rss_kb).c_str(),
      Mb(r.rss_mean_kb).c_str(), Mb(r.rss_max_kb).c_str(), Mb(r.end.anon_kb).c_str(),
      Mb(r.end.file_kb).c_str(), r.end.threads, static_cast<long long>(r.w.models_trained));
  std::fflush(stdout);
}

void CsvHeader(std::FILE* f) {
  std::fprintf(f, "window,elapsed_s,span_s,calls");
  for (const char* m : kMethodNames) std::fprintf(f, ",%s", m);
  std::fprintf(f,
               ",errors,scan_p50_ms,scan_p99_ms,rss_kb,rss_max_kb,rss_mean_kb,rss_anon_kb,"
               "rss_file_kb,threads,trained\n");
}

void CsvRow(std::FILE* f, const Row& r) {
  std::fprintf(f, "%d,%.1f,%.1f,%lld", r.index, r.elapsed_s, r.span_s,
               static_cast<long long>(r.w.TotalCalls()));
  for (int64_t c : r.w.calls) std::fprintf(f, ",%lld", static_cast<long long>(c));
  std::fprintf(f, ",%lld,%.2f,%.2f,%lld,%lld,%lld,%lld,%lld,%d,%lld\n",
               static_cast<long long>(r.w.TotalErrors()), r.p50, r.p99,
               static_cast<long long>(r.end.rss_kb), static_cast<long long>(r.rss_max_kb),
               static_cast<long long>(r.rss_mean_kb), static_cast<long long>(r.end.anon_kb),
               static_cast<long long>(r.end.file_kb), r.end.threads,
               static_cast<long long>(r.w.models_trained));
  std::fflush(f);
}

std::string DefaultServerBinary() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "silhouette-server" : (self.parent_path() / "silhouette-server").string();
}

}  // namespace

int main(int argc, char** argv) {
  std::string server_bin = DefaultServerBinary(), server, csv_path;
  int server_pid = 0, server_threads = 2, clients = 4;
  double duration_s = 600, report_every_s = 30, train_every_s = 30, rss_bound_pct = 10;
  bool keep = false;
  Mix mix;
  CLI::App app{"silhouette-soak: long mixed load on a silhouette-server over loopback"};
  app.add_option("--server-bin", server_bin, "silhouette-server to start")->capture_default_str();
  app.add_option("--server-threads", server_threads, "--threads of the started server")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app.add_option("--server", server, "Attach to this server instead of starting one");
  app.add_option("--server-pid", server_pid, "With --server: its pid, for the memory readings");
  app.add_option("--clients", clients, "Concurrent client threads (connections)")
      ->capture_default_str()
      ->check(CLI::Range(1, 32));
  app.add_option("--duration-s", duration_s, "Length of the measured load")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 86400.0));
  app.add_option("--report-every-s", report_every_s, "Report window")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--train-every-s", train_every_s, "AddExamples + TrainClass of \"churn\"")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--stereo-percent", mix.stereo_percent, "Share of RecognizeStereo calls")
      ->capture_default_str()
      ->check(CLI::Range(0, 80));
  app.add_option("--rss-bound-pct", rss_bound_pct,
                 "Largest RSS growth from the 2nd window to the last that passes")
      ->capture_default_str();
  app.add_option("--csv", csv_path, "Write the per-window rows to this CSV file");
  app.add_flag("--keep", keep, "Keep the temporary store and server log");
  CLI11_PARSE(app, argc, argv);
  if (!server.empty() && app.count("--server-threads") > 0) {
    std::fprintf(stderr, "--server-threads is for a started server, not with --server\n");
    return 1;
  }

  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);

  // The server.
  ServerChild child;
  std::filesystem::path dir;
  pid_t pid = server_pid;
  if (server.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "silhouette-soak-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("mkdtemp");
      return 1;
    }
    dir = tmpl;
    const std::vector<std::string> flags = {"--listen",
                                            "127.0.0.1:0",
                                            "--store",
                                            (dir / "soak.db").string(),
                                            "--no-seed-class",
                                            "--threads",
                                            std::to_string(server_threads)};
    if (!child.Start(server_bin, flags, (dir / "server.log").string(), 60)) {
      std::fprintf(stderr, "could not start %s (log %s):\n%s\n", server_bin.c_str(),
                   child.log_path().c_str(), ReadFile(child.log_path()).c_str());
      child.Stop();
      return 1;
    }
    server = "127.0.0.1:" + std::to_string(child.port());
    pid = child.pid();
    std::printf("server %s pid %d --threads %d, store and log in %s\n", server.c_str(),
                static_cast<int>(pid), server_threads, dir.c_str());
  } else {
    std::printf("server %s (attached), pid %s\n", server.c_str(),
                pid > 0 ? std::to_string(pid).c_str() : "unknown: no memory readings");
  }
  auto finish = [&](int code) {
    if (child.pid() > 0 || child.port() > 0) {
      const bool clean = child.Stop();
      std::printf(
          "server stopped: %s\n",
          clean ? "exit 0" : ("status " + std::to_string(child.status()) + " (not clean)").c_str());
      if (!clean) code = 1;
    }
    if (!dir.empty()) {
      if (code == 0 && !keep) {
        std::filesystem::remove_all(dir);
      } else {
        std::printf("kept %s (server.log, soak.db)\n", dir.c_str());
      }
    }
    return code;
  };

  Load load;
  const auto setup_start = Clock::now();
  if (!SetUp(server, &load)) return finish(1);
  const ProcStatus after_setup = ReadProcStatus(pid);
  std::printf("setup %.1f s; server rss %s MB, threads %d\n", Seconds(Clock::now() - setup_start),
              Mb(after_setup.rss_kb).c_str(), after_setup.threads);
  std::printf("soak: %.0f s, %d clients, window %.0f s, churn training every %.0f s\n", duration_s,
              clients, report_every_s, train_every_s);
  std::fflush(stdout);

  std::FILE* csv = nullptr;
  if (!csv_path.empty()) {
    csv = std::fopen(csv_path.c_str(), "w");
    if (csv == nullptr) {
      std::perror(csv_path.c_str());
      return finish(1);
    }
    CsvHeader(csv);
  }

  // The load.
  const auto start = Clock::now();
  Recorder rec(start);
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back(ClientLoop, c, server, std::cref(load), std::cref(mix), &rec,
                         std::cref(stop));
  }
  threads.emplace_back(TrainerLoop, server, std::cref(load), train_every_s, start, &rec,
                       std::cref(stop));

  std::vector<Row> rows;
  std::vector<double> all_scan_ms;
  Window total;
  int64_t window_rss_max = -1;
  int64_t window_rss_sum = 0, window_rss_samples = 0;
  double window_start_s = 0;
  bool server_lost = false;
  auto close_window = [&]() {
    Row r;
    r.index = static_cast<int>(rows.size()) + 1;
    r.elapsed_s = Seconds(Clock::now() - start);
    r.span_s = r.elapsed_s - window_start_s;
    window_start_s = r.elapsed_s;
    r.w = rec.Take();
    std::sort(r.w.scan_ms.begin(), r.w.scan_ms.end());
    r.p50 = Percentile(r.w.scan_ms, 0.5);
    r.p99 = Percentile(r.w.scan_ms, 0.99);
    r.end = ReadProcStatus(pid);
    r.rss_max_kb = std::max(window_rss_max, r.end.rss_kb);
    if (r.end.rss_kb > 0) window_rss_sum += r.end.rss_kb, ++window_rss_samples;
    if (window_rss_samples > 0) r.rss_mean_kb = window_rss_sum / window_rss_samples;
    window_rss_max = -1;
    window_rss_sum = window_rss_samples = 0;
    for (int m = 0; m < kNumMethods; ++m) total.calls[m] += r.w.calls[m];
    for (const auto& [code, n] : r.w.errors) total.errors[code] += n;
    total.models_trained += r.w.models_trained;
    all_scan_ms.insert(all_scan_ms.end(), r.w.scan_ms.begin(), r.w.scan_ms.end());
    PrintRow(r);
    if (csv != nullptr) CsvRow(csv, r);
    r.w.scan_ms.clear();
    r.w.scan_ms.shrink_to_fit();
    rows.push_back(std::move(r));
  };
  const auto end = start + std::chrono::milliseconds(int64_t(duration_s * 1000));
  auto next_report = start + std::chrono::milliseconds(int64_t(report_every_s * 1000));
  auto next_sample = start;
  while (true) {
    const auto now = Clock::now();
    if (now >= end || g_interrupted) break;
    if (child.port() > 0 && !child.Alive()) {
      std::fprintf(stderr, "[%7.1f s] the server exited (status %d); see %s\n",
                   Seconds(now - start), child.status(), child.log_path().c_str());
      rec.RecordFailure("SERVER_EXITED");
      server_lost = true;
      break;
    }
    if (now >= next_sample) {
      const int64_t rss = ReadProcStatus(pid).rss_kb;
      window_rss_max = std::max(window_rss_max, rss);
      if (rss > 0) window_rss_sum += rss, ++window_rss_samples;
      next_sample += std::chrono::seconds(1);
    }
    if (now >= next_report) {
      close_window();
      next_report += std::chrono::milliseconds(int64_t(report_every_s * 1000));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  stop = true;
  for (auto& t : threads) t.join();
  close_window();  // the last window, with the calls that were in flight at the end
  if (csv != nullptr) std::fclose(csv);

  // Summary.
  const double seconds = Seconds(Clock::now() - start);
  std::sort(all_scan_ms.begin(), all_scan_ms.end());
  std::string calls;
  for (int m = 0; m < kNumMethods; ++m) {
    calls +=
        (m == 0 ? "" : ", ") + std::string(kMethodNames[m]) + " " + std::to_string(total.calls[m]);
  }
  const int64_t errors = total.TotalErrors();
  std::printf("\nsummary: %zu windows, %.1f s%s\n", rows.size(), seconds,
              g_interrupted ? " (interrupted)" : "");
  std::printf("calls %lld (%s); models trained %lld\n", static_cast<long long>(total.TotalCalls()),
              calls.c_str(), static_cast<long long>(total.models_trained));
  std::printf("errors %s\n", ErrorsText(total.errors).c_str());
  std::printf("RecognizeScan: %zu ok, p50 %.1f ms, p99 %.1f ms, max %.1f ms, %.1f scans/s\n",
              all_scan_ms.size(), Percentile(all_scan_ms, 0.5), Percentile(all_scan_ms, 0.99),
              all_scan_ms.empty() ? 0.0 : all_scan_ms.back(), all_scan_ms.size() / seconds);
  int64_t rss_max = -1;
  for (const Row& r : rows) rss_max = std::max(rss_max, r.rss_max_kb);
  const Row& first = rows.front();
  const Row& second = rows.size() > 1 ? rows[1] : rows.front();
  const Row& last = rows.back();
  // Window means, not end readings: with jemalloc the RSS swings by some 10 % within a
  // window as it purges (docs/BENCHMARKS.md, "Soak"), and single readings compared
  // that noise rather than the trend.
  const bool rss_known = second.rss_mean_kb > 0 && last.rss_mean_kb > 0;
  const double growth_pct =
      rss_known ? 100.0 * (last.rss_mean_kb - second.rss_mean_kb) / second.rss_mean_kb : 0;
  std::printf(
      "server RSS (window means): after setup %s MB, window 1 %s MB, window 2 %s MB, last %s "
      "MB; max %s MB",
      Mb(after_setup.rss_kb).c_str(), Mb(first.rss_mean_kb).c_str(), Mb(second.rss_mean_kb).c_str(),
      Mb(last.rss_mean_kb).c_str(), Mb(rss_max).c_str());
  if (rss_known) std::printf("; window 2 -> last %+.1f %%", growth_pct);
  std::printf("\nserver threads: window 1 %d, last %d\n", first.end.threads, last.end.threads);

  const bool errors_ok = errors == 0 && !server_lost;
  const bool rss_ok = !rss_known || growth_pct <= rss_bound_pct;
  std::string why = std::to_string(errors) + " errors";
  if (rss_known) {
    char buf[96];
    std::snprintf(buf, sizeof buf, ", mean RSS window 2 -> last %+.1f %% (bound %.0f %%)",
                  growth_pct, rss_bound_pct);
    why += buf;
  } else {
    why += ", RSS not measured";
  }
  if (rows.size() < 3) why += ", fewer than 3 windows: the memory comparison means little";
  std::printf("verdict: %s (%s)\n", errors_ok && rss_ok ? "PASS" : "FAIL", why.c_str());
  std::fflush(stdout);
  return finish(!errors_ok ? 1 : !rss_ok ? 2 : 0);
}
