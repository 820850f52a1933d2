#include "bench/load_setup.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "proto/convert.h"
#include "silhouette/synth/demo_scenes.h"

namespace silhouette::bench {

std::optional<v1::AddExamplesRequest> MarkedDemoScanExample(const std::string& class_name,
                                                            const std::string& object_class,
                                                            int index, uint64_t seed) {
  const SyntheticScanner scanner({});
  const DemoScene scene = MakeDemoScene(index, seed);
  Result<SyntheticScan> scan = scanner.Capture(scene.scene, scene.scanner_pose, seed + index);
  if (!scan.ok()) return std::nullopt;
  v1::AddExamplesRequest req;
  req.set_class_name(class_name);
  v1::ScanExample* ex = req.add_examples()->mutable_scan();
  ScanToProto(scan->scan, ex->mutable_scan());
  std::vector<int> count(scan->instance_class.size(), 0);
  for (int k = 0; k < scan->scan.size(); ++k) {
    const int id = scan->instance[k];
    if (id > 0 && scan->instance_class[id] == object_class) ++count[id];
  }
  const int best = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  if (count[best] < 200) return std::nullopt;
  for (int k = 0; k < scan->scan.size(); ++k) {
    if (scan->instance[k] == best) ex->mutable_indices()->add_indices(k);
  }
  return req;
}

grpc::Status TrainClass(v1::Models::Stub* models, const std::string& class_name, double deadline_s,
                        v1::TrainResult* result) {
  grpc::ClientContext ctx;
  if (deadline_s > 0) {
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::milliseconds(static_cast<int64_t>(deadline_s * 1000)));
  }
  v1::TrainClassRequest train;
  train.set_class_name(class_name);
  auto reader = models->TrainClass(&ctx, train);
  v1::TrainProgress p, last;
  while (reader->Read(&p)) last = p;
  grpc::Status s = reader->Finish();
  if (result != nullptr) *result = last.result();
  return s;
}

bool AddClass(v1::Models::Stub* models, const std::string& class_name, int scans, uint64_t seed) {
  grpc::ClientContext c0;
  v1::CreateClassRequest create;
  create.set_name(class_name);
  v1::ClassInfo info;
  grpc::Status s = models->CreateClass(&c0, create, &info);
  if (!s.ok() && s.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
    std::fprintf(stderr, "create %s: %s\n", class_name.c_str(), s.error_message().c_str());
    return false;
  }
  int added = 0;
  for (int i = 0; i < 4 * scans && added < scans; ++i) {
    std::optional<v1::AddExamplesRequest> req =
        MarkedDemoScanExample(class_name, class_name, i, seed);
    if (!req) continue;
    grpc::ClientContext ctx;
    v1::AddExamplesResponse resp;
    if (models->AddExamples(&ctx, *req, &resp).ok()) ++added;
  }
  v1::TrainResult result;
  s = TrainClass(models, class_name, 0, &result);
  std::printf("class %-9s %2d examples  %s  cv_auc %.4f\n", class_name.c_str(), added,
              s.ok() ? "trained" : s.error_message().c_str(), result.cv_auc());
  return s.ok();
}

}  // namespace silhouette::bench
