#include "server/core/service_core.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "server/core/class_fitting.h"
#include "server/core/warm_up.h"
#include "silhouette/contours/contour_extractor.h"

namespace silhouette {
namespace {

// Why a marked instance has no positive candidate, and what to change.
std::string UnsegmentedInstanceMessage(const InstanceCoverage& c, size_t instances) {
  const auto percent = [](double f) {
    return std::to_string(static_cast<int>(std::lround(100 * f)));
  };
  const std::string which =
      instances == 1 ? "the marked object" : "marked instance " + std::to_string(c.instance);
  if (c.coverage < 0.05) {
    return which +
           " gives no contour of its own in any training view (too small or too far "
           "in the range image, hidden, or removed as floor)";
  }
  if (c.purity < 0.5) {
    return which + " is joined to unmarked surroundings: the candidate that holds " +
           percent(c.coverage) + " % of it is only " + percent(c.purity) +
           " % marked (mark the whole object, or scan it standing apart from walls and "
           "furniture)";
  }
  return which + " is not one object to the segmentation: the largest candidate holds " +
         percent(c.coverage) +
         " % of it (its parts are not connected in 3D: mark one object per instance)";
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

ServiceCore::ServiceCore(std::unique_ptr<ModelStore> store, Params params)
    : params_(std::move(params)),
      store_(std::move(store)),
      stereo_(store_.get(), params_.stereo, &statistics_),
      detector_(params_.detector),
      labeller_(params_.labeller) {}

Status ServiceCore::LoadModels() {
  std::lock_guard<std::mutex> lock(swap_mu_);
  return LoadModelsLocked();
}

Status ServiceCore::LoadModelsLocked() {
  // The generation first: a change committed during the load moves it past this value,
  // so the next refresh loads again.
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t generation, store_->ChangeGeneration());
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassModel> models, store_->LoadActiveModels());
  SILHOUETTE_RETURN_IF_ERROR(stereo_.Load());
  ModelSet set;
  for (ClassModel& m : models) set.push_back(std::make_shared<const ClassModel>(std::move(m)));
  registry_.ReplaceAll(std::move(set));
  loaded_generation_ = generation;
  return Status::Ok();
}

Result<int> ServiceCore::WarmUp() {
  int models = 0;
  const std::shared_ptr<const ModelSet> range = registry_.Snapshot();
  if (!range->empty()) {
    // Every candidate contour is classified by every model; not counted as a client's.
    Result<Recognition> r = detector_.Run(WarmUpScan(), *range, Detector::Options{}, {});
    if (!r.ok()) return r.status().WithPrefix("warm-up scan");
    models += static_cast<int>(range->size());
  }
  Result<StereoService::Recognition> s =
      stereo_.Recognize(WarmUpPair(), {}, std::nullopt, /*count=*/false);
  if (s.ok()) {
    models += static_cast<int>(s->models.size());
  } else if (s.status().code() != StatusCode::kFailedPrecondition) {
    // FailedPrecondition: no class has stereo examples, nothing to warm.
    return s.status().WithPrefix("warm-up stereo pair");
  }
  return models;
}

Status ServiceCore::RefreshIfChanged() {
  std::lock_guard<std::mutex> lock(swap_mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t generation, store_->ChangeGeneration());
  if (generation == loaded_generation_) return Status::Ok();
  return LoadModelsLocked();
}

Status ServiceCore::BackupStore(const std::string& path) { return store_->BackupTo(path); }

Status ServiceCore::RestoreStore(const std::string& path) {
  std::lock_guard<std::mutex> lock(swap_mu_);
  SILHOUETTE_RETURN_IF_ERROR(store_->RestoreFrom(path));
  return LoadModelsLocked();
}

Status ServiceCore::ExportClass(const std::string& name, const std::string& path) {
  std::error_code ec;
  if (path.empty() || std::filesystem::exists(path, ec)) {
    return Status::InvalidArgument("class file '" + path + "': exists (not overwritten)");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(ClassBundle bundle, store_->ExportClass(name));
  Status written = [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(std::unique_ptr<ModelStore> file, OpenSqliteStore(path));
    return file->ImportClass(bundle).status();
  }();
  if (!written.ok()) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
    return Status::Internal("export of class '" + name + "': " + written.message());
  }
  return Status::Ok();
}

Result<ClassInfo> ServiceCore::ImportClass(const std::string& path, const std::string& rename) {
  const std::string where = "class file";
  std::error_code ec;
  // Opening creates a missing file; a missing file is the caller's mistake.
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Status::InvalidArgument(where + ": not found");
  }
  Result<std::unique_ptr<ModelStore>> file = OpenSqliteStore(path);
  if (!file.ok()) return Status::InvalidArgument(where + ": " + file.status().message());
  Result<std::vector<ClassInfo>> classes = (*file)->ListClasses();
  if (!classes.ok()) return Status::InvalidArgument(where + ": " + classes.status().message());
  if (classes->size() != 1) {
    return Status::InvalidArgument(where + ": holds " + std::to_string(classes->size()) +
                                   " classes, not one (is it a store backup?)");
  }
  Result<ClassBundle> bundle = (*file)->ExportClass(classes->front().name);
  if (!bundle.ok()) return Status::InvalidArgument(where + ": " + bundle.status().message());
  if (!rename.empty()) bundle->name = rename;
  std::lock_guard<std::mutex> lock(swap_mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->ImportClass(*bundle));
  // Serves the imported model and stereo examples (a full reload: imports are rare).
  SILHOUETTE_RETURN_IF_ERROR(LoadModelsLocked());
  return info;
}

Result<ClassInfo> ServiceCore::CreateClass(const std::string& name,
                                           const std::string& description) {
  return store_->CreateClass(name, description);
}

Result<std::vector<ClassInfo>> ServiceCore::ListClasses() { return store_->ListClasses(); }

Result<ClassInfo> ServiceCore::GetClass(const std::string& name) { return store_->GetClass(name); }

std::shared_ptr<const ClassModel> ServiceCore::ActiveModel(int64_t class_id) const {
  for (const auto& m : *registry_.Snapshot()) {
    if (m->class_id == class_id) return m;
  }
  return nullptr;
}

Status ServiceCore::DeleteClass(const std::string& name) {
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->GetClass(name));
  std::lock_guard<std::mutex> lock(swap_mu_);
  SILHOUETTE_RETURN_IF_ERROR(store_->DeleteClass(name));
  registry_.Remove(info.id);
  stereo_.Forget(info.id);
  statistics_.Forget(name);
  return Status::Ok();
}

Result<std::vector<std::pair<StoredContour, bool>>> ServiceCore::ContoursOf(
    const Example& example, const std::vector<uint8_t>& marked, const std::string& field) const {
  std::vector<std::pair<StoredContour, bool>> out;
  auto add = [&](const Contour& contour, int view, bool positive) {
    StoredContour stored;
    stored.view_index = view;
    stored.positive = positive;
    stored.points = contour.points;
    const std::vector<cv::Point2f> points = ToFloatPoints(contour);
    for (DescriptorKind kind : AllDescriptors()) {
      Result<FeatureVector> f = detector_.descriptors().Compute(kind, points);
      if (f.ok()) stored.features.emplace(kind, std::move(f).value());
    }
    // A contour without any feature is useless for training.
    if (!stored.features.empty()) out.emplace_back(std::move(stored), positive);
  };
  if (example.is_silhouette) {
    if (example.silhouette.empty()) return Status::InvalidArgument(field + ".image: empty");
    cv::Mat1b binary = example.silhouette > 0;
    SILHOUETTE_ASSIGN_OR_RETURN(
        std::vector<Contour> contours,
        ContourExtractor(params_.detector.segment.contours).Extract(binary));
    if (contours.empty()) {
      return Status::InvalidArgument(field + ".image: no region large enough for a contour");
    }
    add(contours.front(), 0, true);  // the largest region is the object
  } else {
    Result<std::vector<LabelledContour>> labelled = Status::Internal("unset");
    std::vector<InstanceCoverage> coverage;
    if (example.views.empty()) {
      labelled = labeller_.Label(example.scan, marked, &coverage);
    } else {
      ExampleLabeller::Params p = params_.labeller;
      p.views = example.views;
      labelled = ExampleLabeller(p).Label(example.scan, marked, &coverage);
    }
    if (!labelled.ok()) return labelled.status().WithPrefix(field);
    // Refused only when a marked object is not one object to the segmentation.
    for (const InstanceCoverage& c : coverage) {
      if (c.positives > 0) continue;
      return Status::InvalidArgument(field + ": " + UnsegmentedInstanceMessage(c, coverage.size()));
    }
    for (const LabelledContour& lc : *labelled) add(lc.contour, lc.view_index, lc.positive);
  }
  const bool any_positive =
      std::any_of(out.begin(), out.end(), [](const auto& e) { return e.second; });
  if (!any_positive) {
    return Status::InvalidArgument(field +
                                   ": no candidate of the marked object has a shape feature "
                                   "(it is too small or too thin in the range image)");
  }
  return out;
}

Result<ServiceCore::AddSummary> ServiceCore::AddExamples(const std::string& class_name,
                                                         const std::vector<Example>& examples) {
  if (examples.empty()) return Status::InvalidArgument("examples: at least one example is needed");
  if (static_cast<int>(examples.size()) > params_.max_examples_per_call) {
    return Status::InvalidArgument("examples: " + std::to_string(examples.size()) +
                                   " given, at most " +
                                   std::to_string(params_.max_examples_per_call) + " per call");
  }
  // Every marking first: a bad one is refused before any example is labelled.
  std::vector<std::vector<uint8_t>> marked(examples.size());
  for (size_t i = 0; i < examples.size(); ++i) {
    const Example& e = examples[i];
    if (e.is_silhouette) continue;
    SILHOUETTE_ASSIGN_OR_RETURN(marked[i],
                                MarkCells(e.scan, e.cell_of_point, e.marking, detector_.segmenter(),
                                          "examples[" + std::to_string(i) + "].scan"));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->GetClass(class_name));
  AddSummary summary;
  std::vector<NewExample> rows;
  for (size_t i = 0; i < examples.size(); ++i) {
    const std::string field = "examples[" + std::to_string(i) + "]";
    SILHOUETTE_ASSIGN_OR_RETURN(auto contours, ContoursOf(examples[i], marked[i], field));
    NewExample row;
    row.source = examples[i].is_silhouette ? "silhouette" : "scan";
    for (auto& [contour, positive] : contours) {
      (positive ? summary.positives : summary.negatives)++;
      row.contours.push_back(std::move(contour));
    }
    rows.push_back(std::move(row));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(summary.example_ids, store_->AddExamples(info.id, rows));
  return summary;
}

Result<ServiceCore::TrainSummary> ServiceCore::Train(const std::string& class_name,
                                                     const TrainOptions& options,
                                                     const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, store_->GetClass(class_name));
  auto renewed = start;
  auto report = [&](double f, const std::string& stage) {
    // Keeps the lease while training runs; a failed renewal only risks another
    // replica training the class too (both models are stored, the later one wins).
    if (std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - renewed)
            .count() > params_.training_lease_ms / 3.0) {
      (void)store_->AcquireTrainingLease(info.id, params_.replica_id, params_.training_lease_ms);
      renewed = std::chrono::steady_clock::now();
    }
    if (progress) progress(f, stage);
  };
  {
    std::lock_guard<std::mutex> lock(training_mu_);
    if (!training_.insert(info.id).second) {
      return Status::FailedPrecondition("class '" + class_name + "' is already being trained");
    }
  }
  struct Release {
    ServiceCore* core;
    int64_t id;
    bool leased = false;
    ~Release() {
      // A release that fails leaves the lease to expire (training_lease_ms).
      if (leased) (void)core->store_->ReleaseTrainingLease(id, core->params_.replica_id);
      std::lock_guard<std::mutex> lock(core->training_mu_);
      core->training_.erase(id);
    }
  } release{this, info.id};
  // The store's lease keeps other replicas off this class while it trains.
  if (Status lease =
          store_->AcquireTrainingLease(info.id, params_.replica_id, params_.training_lease_ms);
      !lease.ok()) {
    if (lease.code() != StatusCode::kFailedPrecondition) return lease;
    return Status::FailedPrecondition("class '" + class_name +
                                      "' is already being trained: " + lease.message());
  }
  release.leased = true;

  const std::vector<DescriptorKind> kinds =
      options.descriptors.empty() ? params_.default_descriptors : options.descriptors;
  report(0.0, "loading examples");
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StoredContour> own, store_->LoadContours(info.id));
  // Other classes' positives, by class, as candidate negatives.
  std::vector<std::pair<std::string, std::vector<StoredContour>>> others;
  if (options.other_classes != OtherClassNegatives::kNone) {
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassInfo> classes, store_->ListClasses());
    for (const ClassInfo& other : classes) {
      if (other.id == info.id) continue;
      SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StoredContour> theirs,
                                  store_->LoadContours(other.id));
      std::erase_if(theirs, [](const StoredContour& c) { return !c.positive; });
      if (!theirs.empty()) others.emplace_back(other.name, std::move(theirs));
    }
  }

  // Contours stored before a descriptor existed (or was asked for) get its feature from
  // their kept points, and the store keeps it, so the next training reads it back.
  report(0.02, "computing missing features");
  std::vector<ContourFeature> computed;
  const auto complete = [&](std::vector<StoredContour>& list) {
    for (StoredContour& c : list) {
      for (DescriptorKind kind : kinds) {
        if (c.features.count(kind) != 0) continue;
        const std::vector<cv::Point2f> pts(c.points.begin(), c.points.end());
        Result<FeatureVector> f = detector_.descriptors().Compute(kind, pts);
        if (!f.ok()) continue;  // degenerate for this descriptor: not a training example
        computed.push_back(ContourFeature{c.id, kind, *f});
        c.features.emplace(kind, std::move(f).value());
      }
    }
  };
  complete(own);
  for (auto& [name, list] : others) complete(list);
  if (!computed.empty()) SILHOUETTE_RETURN_IF_ERROR(store_->AddFeatures(computed));

  const ClassTrainer trainer(params_.trainer);
  ClassFitInput input;
  input.descriptors = kinds;
  input.own = &own;
  input.calibration = params_.calibration;
  input.augmentation = params_.augmentation;
  input.descriptors_of = &detector_.descriptors();
  if (options.target_fp_rate) input.calibration.target_fp_rate = *options.target_fp_rate;
  SILHOUETTE_RETURN_IF_ERROR(input.calibration.Validate());
  TrainSummary summary;
  // Without other classes, one fit; with them, the class's own model first decides
  // (kDistinct) which of them are another kind of object, then the final fit.
  const bool screen = options.other_classes == OtherClassNegatives::kDistinct && !others.empty();
  const double fit_span = screen ? 0.45 : 0.9;
  double fit_base = 0.05;
  const auto fit_progress = [&](double f, const std::string& what) {
    report(fit_base + fit_span * f, what);
  };
  std::optional<ClassModel> own_model;
  if (screen) {
    SILHOUETTE_ASSIGN_OR_RETURN(own_model, FitClassModel(trainer, input, fit_progress));
    fit_base += fit_span;
  }
  for (const auto& [name, list] : others) {
    std::vector<const StoredContour*> positives;
    for (const StoredContour& c : list) positives.push_back(&c);
    if (own_model) {
      const double share = ShareTakenAsOwn(*own_model, positives);
      if (share >= kSameKindShare) {
        summary.same_kind_classes.push_back({name, share});
        continue;
      }
    }
    summary.negative_classes.push_back(name);
    input.other_negatives.insert(input.other_negatives.end(), positives.begin(), positives.end());
  }
  ClassModel model;
  if (own_model && input.other_negatives.empty()) {
    model = std::move(*own_model);  // every other class is of the same kind
  } else {
    SILHOUETTE_ASSIGN_OR_RETURN(model, FitClassModel(trainer, input, fit_progress));
  }
  model.class_id = info.id;
  model.class_name = info.name;
  report(0.96, "saving model");
  {
    std::lock_guard<std::mutex> lock(swap_mu_);
    SILHOUETTE_ASSIGN_OR_RETURN(model.version, store_->SaveModel(model));
    registry_.Put(std::make_shared<const ClassModel>(model));
  }
  // The model is saved and served; a failed clean-up only leaves old versions longer
  // (the next training prunes again).
  summary.retention = store_->PruneVersions(info.id, params_.keep_versions);
  report(1.0, "done");
  summary.model = std::move(model);
  summary.duration_ms = MsSince(start);
  return summary;
}

Result<std::vector<ModelVersion>> ServiceCore::ListVersions(const std::string& class_name) {
  SILHOUETTE_ASSIGN_OR_RETURN(const ClassInfo info, store_->GetClass(class_name));
  return store_->ListVersions(info.id);
}

Result<ClassInfo> ServiceCore::ActivateVersion(const std::string& class_name, int64_t version) {
  SILHOUETTE_ASSIGN_OR_RETURN(const ClassInfo info, store_->GetClass(class_name));
  if (version < 1) {
    return Status::InvalidArgument("version: must be >= 1, got " + std::to_string(version));
  }
  {
    // As a training's save and swap: a reload never puts the version before back.
    std::lock_guard<std::mutex> lock(swap_mu_);
    SILHOUETTE_RETURN_IF_ERROR(store_->ActivateVersion(info.id, version));
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ModelVersion> versions, store_->ListVersions(info.id));
    for (ModelVersion& v : versions) {
      if (v.model.version != version) continue;
      registry_.Put(std::make_shared<const ClassModel>(std::move(v.model)));
      break;
    }
  }
  return store_->GetClass(class_name);
}

Result<Recognition> ServiceCore::Recognize(const Scan& scan, const Detector::Options& options,
                                           const std::vector<std::string>& class_names,
                                           const Detector::CancelCheck& cancel) {
  std::shared_ptr<const ModelSet> snapshot = registry_.Snapshot();
  ModelSet selected;
  if (class_names.empty()) {
    selected = *snapshot;
  } else {
    for (size_t i = 0; i < class_names.size(); ++i) {
      auto it = std::find_if(snapshot->begin(), snapshot->end(),
                             [&](const auto& m) { return m->class_name == class_names[i]; });
      if (it != snapshot->end()) {
        selected.push_back(*it);
        continue;
      }
      Result<ClassInfo> info = store_->GetClass(class_names[i]);
      const std::string field = "options.classes[" + std::to_string(i) + "]";
      if (!info.ok()) return info.status().WithPrefix(field);
      return Status::FailedPrecondition(field + ": class '" + class_names[i] +
                                        "' has no trained model yet (call TrainClass)");
    }
  }
  const auto started = std::chrono::steady_clock::now();
  Result<Recognition> out = detector_.Run(scan, selected, options, cancel);
  if (!out.ok()) return out;
  std::vector<std::pair<std::string, int64_t>> ran;
  for (const auto& m : selected) ran.emplace_back(m->class_name, m->version);
  std::vector<std::string> found;
  for (const Detection& d : out->detections) found.push_back(d.class_name);
  statistics_.Record(
      ClassStatistics::Pipeline::kRange, ran, found,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return out;
}

}  // namespace silhouette
