#include "server/demo_seed.h"

#include <spdlog/spdlog.h>

#include "silhouette/synth/demo_scenes.h"

namespace silhouette {

Status SeedDemoClassIfEmpty(ServiceCore& core, const DemoSeedParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassInfo> classes, core.ListClasses());
  if (!classes.empty()) return Status::Ok();
  spdlog::info("\"event\":\"demo_seed_start\",\"class\":\"{}\",\"scans\":{}", kDemoClassName,
               params.scans);
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<DemoTrainingScan> scans,
                              MakeDemoTrainingScans(params.scans, params.seed));
  SILHOUETTE_ASSIGN_OR_RETURN(
      ClassInfo info,
      core.CreateClass(kDemoClassName, "demo: a person standing, from generated scans"));
  // One call per scan: a scan where the person is not segmented as one contour gives
  // no positive ("in case of correct segmentation", sec. 5) and is skipped.
  ServiceCore::AddSummary total;
  int used = 0;
  for (DemoTrainingScan& s : scans) {
    ServiceCore::Example ex;
    ex.scan = std::move(s.scan);
    ex.marked = std::move(s.marked);
    Result<ServiceCore::AddSummary> one = core.AddExamples(info.name, {ex});
    if (!one.ok()) continue;
    total.positives += one->positives;
    total.negatives += one->negatives;
    ++used;
  }
  Result<ServiceCore::AddSummary> added = total;
  if (used < 3)
    added = Status::FailedPrecondition("only " + std::to_string(used) + " usable scans");
  Result<ServiceCore::TrainSummary> trained =
      added.ok() ? core.Train(info.name, {}) : Result<ServiceCore::TrainSummary>(added.status());
  if (!trained.ok()) {
    // Leave no half-seeded class behind: the next start tries again.
    (void)core.DeleteClass(info.name);
    return trained.status().WithPrefix("demo seed");
  }
  spdlog::info(
      "\"event\":\"demo_seed_done\",\"class\":\"{}\",\"scans_used\":{},\"positives\":{},"
      "\"negatives\":{},"
      "\"version\":{},\"cv_auc\":{:.4f},\"ms\":{:.0f}",
      kDemoClassName, used, added->positives, added->negatives, trained->model.version,
      trained->model.MeanCvAuc(), trained->duration_ms);
  return Status::Ok();
}

}  // namespace silhouette
