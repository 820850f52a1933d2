#include "server/core/stereo_service.h"

#include <algorithm>
#include <chrono>
#include <utility>

namespace silhouette {
namespace {

StereoRecogniser::Params WithRule(StereoRecogniser::Params p, StereoRule rule) {
  p.rule = rule;
  return p;
}

}  // namespace

StereoService::StereoService(ModelStore* store, const Params& params, ClassStatistics* statistics)
    : params_(params),
      store_(store),
      statistics_(statistics),
      maker_(params.examples),
      thesis_(WithRule(params.recogniser, StereoRule::kThesis)),
      fused_(WithRule(params.recogniser, StereoRule::kFused)) {}

Status StereoService::Load() {
  // Not while an AddExamples stores and swaps: its model would be replaced by an older one.
  std::lock_guard<std::mutex> lock(add_mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StereoSignature> signatures,
                              store_->LoadStereoSignatures());
  ModelRegistry<StereoClassModel>::Set set;
  for (const StereoSignature& s : signatures) {
    Result<StereoClassModel> model = fused_.Prepare(s);
    if (!model.ok()) return model.status().WithPrefix("stereo class '" + s.class_name + "'");
    set.push_back(std::make_shared<const StereoClassModel>(std::move(model).value()));
  }
  registry_.ReplaceAll(std::move(set));
  return Status::Ok();
}

std::shared_ptr<const StereoClassModel> StereoService::Model(int64_t class_id) const {
  for (const auto& m : *registry_.Snapshot()) {
    if (m->class_id == class_id) return m;
  }
  return nullptr;
}

Result<std::shared_ptr<const StereoClassModel>> StereoService::Reload(int64_t class_id) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StereoSignature> signatures,
                              store_->LoadStereoSignatures());
  for (const StereoSignature& s : signatures) {
    if (s.class_id != class_id) continue;
    SILHOUETTE_ASSIGN_OR_RETURN(StereoClassModel model, fused_.Prepare(s));
    auto shared = std::make_shared<const StereoClassModel>(std::move(model));
    registry_.Put(shared);
    return shared;
  }
  return Status::Internal("stereo class " + std::to_string(class_id) +
                          ": stored examples vanished");
}

Result<StereoService::AddSummary> StereoService::AddExamples(
    const std::string& class_name, const std::vector<TrainingPair>& pairs) {
  if (pairs.empty()) return Status::InvalidArgument("examples: empty");
  if (static_cast<int>(pairs.size()) > params_.max_examples_per_call) {
    return Status::InvalidArgument("examples: " + std::to_string(pairs.size()) +
                                   " pairs, at most " +
                                   std::to_string(params_.max_examples_per_call) + " per call");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->GetClass(class_name));
  AddSummary summary;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string field = "examples[" + std::to_string(i) + "]";
    const TrainingPair& p = pairs[i];
    cv::Mat mask = p.mask;
    if (p.box) {
      Result<cv::Mat> boxed = StereoExampleMaker::MaskOfBox(p.pair.left, *p.box);
      if (!boxed.ok()) return boxed.status().WithPrefix(field);
      mask = std::move(boxed).value();
    }
    Result<StereoExample> e = maker_.Make(p.pair, mask);
    if (!e.ok()) {
      // The pair, not the server, is at fault: the client learns which and why.
      return Status::InvalidArgument(field + ": " + e.status().message());
    }
    summary.examples.push_back(std::move(e).value());
  }
  std::lock_guard<std::mutex> lock(add_mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(summary.example_ids,
                              store_->AddStereoExamples(info.id, summary.examples));
  SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const StereoClassModel> model, Reload(info.id));
  summary.class_scale_m = model->train_scale_m;
  summary.class_silhouette_scale_m = model->train_silhouette_scale_m;
  return summary;
}

Result<StereoService::Recognition> StereoService::Recognize(
    const StereoPair& pair, const std::vector<std::string>& class_names,
    std::optional<StereoRule> rule, bool count) {
  const auto started = std::chrono::steady_clock::now();
  std::shared_ptr<const ModelRegistry<StereoClassModel>::Set> snapshot = registry_.Snapshot();
  Recognition out;
  if (class_names.empty()) {
    for (const auto& m : *snapshot) out.models.push_back(*m);
    if (out.models.empty()) {
      return Status::FailedPrecondition(
          "no class has stereo examples yet (call AddStereoExamples)");
    }
  } else {
    for (const std::string& name : class_names) {
      SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->GetClass(name));
      auto it = std::find_if(snapshot->begin(), snapshot->end(),
                             [&](const auto& m) { return m->class_id == info.id; });
      if (it == snapshot->end()) {
        return Status::FailedPrecondition("class '" + name +
                                          "' has no stereo examples (call AddStereoExamples)");
      }
      out.models.push_back(**it);
    }
  }
  out.rule = rule.value_or(params_.recogniser.rule);
  const StereoRecogniser& recogniser = out.rule == StereoRule::kThesis ? thesis_ : fused_;
  SILHOUETTE_ASSIGN_OR_RETURN(out.result, recogniser.Recognise(pair, out.models));
  if (count && statistics_ != nullptr) {
    std::vector<std::pair<std::string, int64_t>> ran;
    for (const StereoClassModel& m : out.models) ran.emplace_back(m.class_name, 0);
    std::vector<std::string> found;
    if (out.result.answer >= 0) {
      found.push_back(out.models[out.result.candidates[out.result.answer].model].class_name);
    }
    statistics_->Record(
        ClassStatistics::Pipeline::kStereo, ran, found,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  }
  return out;
}

}  // namespace silhouette
