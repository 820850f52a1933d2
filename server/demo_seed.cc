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
  std::vector<ServiceCore::Example> examples;
  for (DemoTrainingScan& s : scans) {
    ServiceCore::Example ex;
    ex.scan = std::move(s.scan);
    ex.marked = std::move(s.marked);
    examples.push_back(std::move(ex));
  }
  Result<ServiceCore::AddSummary> added = core.AddExamples(info.name, examples);
  Result<ServiceCore::TrainSummary> trained =
      added.ok() ? core.Train(info.name, {}) : Result<ServiceCore::TrainSummary>(added.status());
  if (!trained.ok()) {
    // Leave no half-seeded class behind: the next start tries again.
    (void)core.DeleteClass(info.name);
    return trained.status().WithPrefix("demo seed");
  }
  spdlog::info(
      "\"event\":\"demo_seed_done\",\"class\":\"{}\",\"positives\":{},\"negatives\":{},"
      "\"version\":{},\"cv_auc\":{:.4f},\"ms\":{:.0f}",
      kDemoClassName, added->positives, added->negatives, trained->model.version,
      trained->model.MeanCvAuc(), trained->duration_ms);
  return Status::Ok();
}

}  // namespace silhouette
