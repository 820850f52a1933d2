#include "server/grpc/grpc_services.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

#include "server/core/scratch_file.h"
#include "server/grpc/request_convert.h"
#include "server/grpc/request_log.h"
#include "server/grpc/status_mapping.h"

namespace silhouette {
namespace {

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

// RESOURCE_EXHAUSTED when a call carries more examples than the limit.
grpc::Status CheckExampleCount(int count, const FrontEndLimits& limits) {
  if (count <= limits.max_examples_per_request) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                      "examples: " + std::to_string(count) + " in one call, at most " +
                          std::to_string(limits.max_examples_per_request) +
                          " (--max-examples-per-upload); send them in several calls");
}

// Stops a pipeline run when the client gave up or its deadline passed.
Detector::CancelCheck CancelCheckFor(grpc::ServerContext* ctx) {
  return [ctx]() {
    if (ctx->deadline() < std::chrono::system_clock::now()) {
      return Status::DeadlineExceeded("deadline passed during recognition");
    }
    if (ctx->IsCancelled()) return Status::Cancelled("client cancelled the request");
    return Status::Ok();
  };
}

}  // namespace

grpc::Status RecognitionService::Recognize(grpc::ServerContext* ctx,
                                           const Result<ScanFromWire>& scan,
                                           const v1::RecognizeOptions& options,
                                           v1::RecognizeScanResponse* resp) {
  if (!scan.ok()) return ToGrpc(scan.status());
  Detector::Options run;
  Status applied = ApplyRecognizeOptions(options, &run);
  if (!applied.ok()) return ToGrpc(applied);
  std::vector<std::string> classes(options.classes().begin(), options.classes().end());
  Result<Recognition> out = core_->Recognize(scan->scan, run, classes, CancelCheckFor(ctx));
  if (!out.ok()) return ToGrpc(out.status());
  if (metrics_ != nullptr) {
    metrics_->ObserveStages(out->times);
    for (const Detection& d : out->detections) metrics_->CountDetection(d.class_name);
  }
  RecognitionToProto(*out, options.return_range_image(), scan->scan.CountValid(), resp);
  return grpc::Status::OK;
}

grpc::Status RecognitionService::RecognizeScan(grpc::ServerContext* ctx,
                                               const v1::RecognizeScanRequest* req,
                                               v1::RecognizeScanResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kRecognize, "Recognition.RecognizeScan");
  if (!ticket.ok()) return ticket.status();
  return Recognize(ctx,
                   ScanFromCloudOrFile(req->has_scan() ? &req->scan() : nullptr,
                                       req->has_scan_file() ? &req->scan_file() : nullptr,
                                       limits_.scan, "scan", "scan_file"),
                   req->options(), resp);
}

grpc::Status RecognitionService::RecognizeScanStream(
    grpc::ServerContext* ctx, grpc::ServerReader<v1::RecognizeScanChunk>* reader,
    v1::RecognizeScanResponse* resp) {
  const CallGate::Ticket ticket =
      gate_->Admit(ctx, Scope::kRecognize, "Recognition.RecognizeScanStream");
  if (!ticket.ok()) return ticket.status();
  v1::RecognizeScanChunk first;
  if (!reader->Read(&first)) return Invalid("stream: no chunk received");
  v1::PointCloud cloud = first.scan();
  std::string* data = cloud.mutable_data();
  v1::RecognizeScanChunk chunk;
  int index = 1;
  while (reader->Read(&chunk)) {
    // After the first chunk only more bytes come: a header field or options there would
    // be ignored, so the sender is told instead.
    const std::string at = "chunk[" + std::to_string(index) + "]";
    if (chunk.has_options()) {
      return Invalid(at + ".options: only the first chunk carries options");
    }
    v1::PointCloud header = chunk.scan();
    header.clear_data();
    std::vector<const google::protobuf::FieldDescriptor*> set;
    header.GetReflection()->ListFields(header, &set);
    if (!set.empty()) {
      return Invalid(at + ".scan." + set.front()->name() +
                     ": only data may be set after the first chunk (the header is the first's)");
    }
    if (static_cast<int64_t>(data->size() + chunk.scan().data().size()) >
        limits_.max_stream_bytes) {
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "stream: more than " + std::to_string(limits_.max_stream_bytes) + " bytes of scan data");
    }
    data->append(chunk.scan().data());
    ++index;
  }
  return Recognize(ctx, ScanFromProto(cloud, limits_.scan, "scan"), first.options(), resp);
}

grpc::Status RecognitionService::RecognizeStereo(grpc::ServerContext* ctx,
                                                 const v1::RecognizeStereoRequest* req,
                                                 v1::RecognizeStereoResponse* resp) {
  const CallGate::Ticket ticket =
      gate_->Admit(ctx, Scope::kRecognize, "Recognition.RecognizeStereo");
  if (!ticket.ok()) return ticket.status();
  if (!req->has_pair()) return Invalid("pair: missing");
  Result<StereoPair> pair = StereoPairFromProto(req->pair(), limits_.scan, "pair");
  if (!pair.ok()) return ToGrpc(pair.status());
  Result<std::optional<StereoRule>> rule = StereoRuleFromProto(req->rule(), "rule");
  if (!rule.ok()) return ToGrpc(rule.status());
  std::vector<std::string> classes(req->classes().begin(), req->classes().end());
  Result<StereoService::Recognition> out = core_->stereo().Recognize(*pair, classes, *rule);
  if (!out.ok()) return ToGrpc(out.status());
  StereoRecognitionToProto(out->result, out->models, req->return_mask(), resp);
  if (metrics_ != nullptr) {
    metrics_->ObserveStages(out->result.times);
    if (!resp->class_name().empty()) metrics_->CountDetection(resp->class_name());
  }
  return grpc::Status::OK;
}

void DescriptorModelToProto(const DescriptorModel& model, v1::DescriptorModelInfo* out) {
  const SvmClassifier::Selection& s = model.svm.selection();
  out->set_descriptor_name(std::string(DescriptorName(model.kind)));
  out->set_kernel(KernelName(s.kernel));
  out->set_c(s.c);
  out->set_gamma(s.gamma);
  out->set_threshold(s.threshold);
  out->set_cv_auc(s.cv_auc);
  out->set_cv_accuracy(s.cv_accuracy);
  out->set_positives(model.positives);
  out->set_negatives(model.negatives);
  if (model.eigenspace) out->set_eigenspace_dimensions(model.eigenspace->basis_size());
}

void ModelsService::FillClassInfo(const ClassInfo& info, v1::ClassInfo* out) const {
  out->set_name(info.name);
  out->set_description(info.description);
  out->set_created_unix_ms(info.created_unix_ms);
  out->set_active_version(info.active_version);
  out->set_cv_auc(info.active_cv_auc);
  out->set_target_fp_rate(info.active_target_fp_rate);
  out->set_expected_recall(info.active_expected_recall);
  out->set_num_examples(info.num_examples);
  out->set_num_positive_contours(info.num_positive_contours);
  out->set_num_negative_contours(info.num_negative_contours);
  if (auto model = core_->ActiveModel(info.id)) {
    for (const DescriptorModel& d : model->descriptors)
      DescriptorModelToProto(d, out->add_models());
  }
  out->set_num_stereo_examples(info.num_stereo_examples);
  if (auto stereo = core_->stereo().Model(info.id)) {
    out->set_stereo_scale_m(stereo->train_scale_m);
    out->set_stereo_silhouette_scale_m(stereo->train_silhouette_scale_m);
  }
}

grpc::Status ModelsService::CreateClass(grpc::ServerContext* ctx, const v1::CreateClassRequest* req,
                                        v1::ClassInfo* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.CreateClass");
  if (!ticket.ok()) return ticket.status();
  Result<ClassInfo> info = core_->CreateClass(req->name(), req->description());
  if (!info.ok()) return ToGrpc(info.status());
  FillClassInfo(*info, resp);
  return grpc::Status::OK;
}

grpc::Status ModelsService::ListClasses(grpc::ServerContext* ctx, const v1::ListClassesRequest*,
                                        v1::ListClassesResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kRecognize, "Models.ListClasses");
  if (!ticket.ok()) return ticket.status();
  Result<std::vector<ClassInfo>> classes = core_->ListClasses();
  if (!classes.ok()) return ToGrpc(classes.status());
  for (const ClassInfo& c : *classes) FillClassInfo(c, resp->add_classes());
  return grpc::Status::OK;
}

grpc::Status ModelsService::GetClass(grpc::ServerContext* ctx, const v1::GetClassRequest* req,
                                     v1::ClassInfo* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kRecognize, "Models.GetClass");
  if (!ticket.ok()) return ticket.status();
  Result<ClassInfo> info = core_->GetClass(req->name());
  if (!info.ok()) return ToGrpc(info.status());
  FillClassInfo(*info, resp);
  return grpc::Status::OK;
}

grpc::Status ModelsService::DeleteClass(grpc::ServerContext* ctx, const v1::DeleteClassRequest* req,
                                        v1::DeleteClassResponse*) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.DeleteClass");
  if (!ticket.ok()) return ticket.status();
  return ToGrpc(core_->DeleteClass(req->name()));
}

grpc::Status ModelsService::AddExamples(grpc::ServerContext* ctx, const v1::AddExamplesRequest* req,
                                        v1::AddExamplesResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.AddExamples");
  if (!ticket.ok()) return ticket.status();
  if (req->class_name().empty()) return Invalid("class_name: missing");
  if (grpc::Status st = CheckExampleCount(req->examples_size(), limits_); !st.ok()) return st;
  Result<std::vector<ServiceCore::Example>> examples = ExamplesFromProto(*req, limits_.scan);
  if (!examples.ok()) return ToGrpc(examples.status());
  if (ctx->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
  Result<ServiceCore::AddSummary> summary = core_->AddExamples(req->class_name(), *examples);
  if (!summary.ok()) return ToGrpc(summary.status());
  for (int64_t id : summary->example_ids) resp->add_example_ids(id);
  resp->set_positive_contours(summary->positives);
  resp->set_negative_contours(summary->negatives);
  return grpc::Status::OK;
}

grpc::Status ModelsService::TrainClass(grpc::ServerContext* ctx, const v1::TrainClassRequest* req,
                                       grpc::ServerWriter<v1::TrainProgress>* writer) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.TrainClass");
  if (!ticket.ok()) return ticket.status();
  if (req->class_name().empty()) return Invalid("class_name: missing");
  ServiceCore::TrainOptions options;
  for (int i = 0; i < req->descriptors_size(); ++i) {
    const auto kind = DescriptorFromName(req->descriptors(i));
    if (!kind) {
      return Invalid("descriptors[" + std::to_string(i) + "]: unknown descriptor '" +
                     req->descriptors(i) + "'");
    }
    options.descriptors.push_back(*kind);
  }
  if (req->has_target_fp_rate()) options.target_fp_rate = req->target_fp_rate();
  switch (req->other_class_negatives()) {
    case v1::TrainClassRequest::OTHER_CLASSES_DEFAULT:
    case v1::TrainClassRequest::OTHER_CLASSES_DISTINCT:
      options.other_classes = ServiceCore::OtherClassNegatives::kDistinct;
      break;
    case v1::TrainClassRequest::OTHER_CLASSES_NONE:
      options.other_classes = ServiceCore::OtherClassNegatives::kNone;
      break;
    case v1::TrainClassRequest::OTHER_CLASSES_ALL:
      options.other_classes = ServiceCore::OtherClassNegatives::kAll;
      break;
    default:
      return Invalid("other_class_negatives: unknown value " +
                     std::to_string(req->other_class_negatives()));
  }
  const auto started = std::chrono::steady_clock::now();
  Result<ServiceCore::TrainSummary> summary =
      core_->Train(req->class_name(), options, [&](double fraction, const std::string& stage) {
        if (ctx->IsCancelled()) return;  // training finishes; the client just stops listening
        v1::TrainProgress p;
        p.set_fraction(fraction);
        p.set_stage(stage);
        writer->Write(p);
      });
  if (metrics_ != nullptr) {
    metrics_->ObserveTraining(
        req->class_name(), summary.ok(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  }
  if (!summary.ok()) return ToGrpc(summary.status());
  v1::TrainProgress last;
  last.set_fraction(1.0);
  last.set_stage("done");
  v1::TrainResult* result = last.mutable_result();
  result->set_model_version(summary->model.version);
  result->set_cv_auc(summary->model.MeanCvAuc());
  result->set_duration_ms(summary->duration_ms);
  result->set_decision_threshold(summary->model.calibration.threshold);
  result->set_target_fp_rate(summary->model.calibration.target_fp_rate);
  result->set_expected_recall(summary->model.calibration.expected_recall);
  for (const std::string& name : summary->negative_classes) result->add_negative_classes(name);
  for (const auto& same : summary->same_kind_classes) {
    v1::SameKindClass* out = result->add_same_kind_classes();
    out->set_name(same.name);
    out->set_share_taken(same.share);
  }
  for (const DescriptorModel& d : summary->model.descriptors) {
    DescriptorModelToProto(d, result->add_models());
  }
  writer->Write(last);
  if (!summary->retention.ok()) {
    spdlog::warn("\"event\":\"prune_versions_failed\",\"class\":\"{}\",\"error\":\"{}\"",
                 JsonEscape(req->class_name()), JsonEscape(summary->retention.ToString()));
  }
  return grpc::Status::OK;
}

grpc::Status ModelsService::ListVersions(grpc::ServerContext* ctx,
                                         const v1::ListVersionsRequest* req,
                                         v1::ListVersionsResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kRecognize, "Models.ListVersions");
  if (!ticket.ok()) return ticket.status();
  if (req->name().empty()) return Invalid("name: missing");
  Result<std::vector<ModelVersion>> versions = core_->ListVersions(req->name());
  if (!versions.ok()) return ToGrpc(versions.status());
  for (const ModelVersion& v : *versions) {
    v1::ModelVersionInfo* out = resp->add_versions();
    out->set_version(v.model.version);
    out->set_created_unix_ms(v.created_unix_ms);
    out->set_active(v.active);
    out->set_cv_auc(v.model.MeanCvAuc());
    for (const DescriptorModel& d : v.model.descriptors)
      DescriptorModelToProto(d, out->add_models());
    out->set_decision_threshold(v.model.calibration.threshold);
    out->set_target_fp_rate(v.model.calibration.target_fp_rate);
    out->set_expected_recall(v.model.calibration.expected_recall);
  }
  return grpc::Status::OK;
}

grpc::Status ModelsService::GetClassStatistics(grpc::ServerContext* ctx,
                                               const v1::GetClassStatisticsRequest* req,
                                               v1::GetClassStatisticsResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kRecognize, "Models.GetClassStatistics");
  if (!ticket.ok()) return ticket.status();
  const std::set<std::string> names(req->names().begin(), req->names().end());
  for (const std::string& name : names) {
    // An unknown name is NOT_FOUND; a known class never used has no entry.
    if (Result<ClassInfo> info = core_->GetClass(name); !info.ok()) {
      return ToGrpc(info.status().WithPrefix("names"));
    }
  }
  for (const ClassStatistics::Entry& e : core_->Statistics()) {
    if (!names.empty() && names.count(e.class_name) == 0) continue;
    v1::ClassStatistics* out = resp->add_classes();
    out->set_class_name(e.class_name);
    out->set_pipeline(PipelineName(e.pipeline));
    out->set_requests(e.requests);
    out->set_detections(e.detections);
    out->set_mean_latency_ms(e.requests > 0 ? 1000 * e.total_seconds / e.requests : 0);
    out->set_max_latency_ms(1000 * e.max_seconds);
    out->set_last_used_unix_ms(e.last_used_unix_ms);
    out->set_model_version(e.model_version);
  }
  return grpc::Status::OK;
}

grpc::Status ModelsService::ActivateVersion(grpc::ServerContext* ctx,
                                            const v1::ActivateVersionRequest* req,
                                            v1::ClassInfo* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.ActivateVersion");
  if (!ticket.ok()) return ticket.status();
  if (req->name().empty()) return Invalid("name: missing");
  Result<ClassInfo> info = core_->ActivateVersion(req->name(), req->version());
  if (!info.ok()) return ToGrpc(info.status());
  FillClassInfo(*info, resp);
  return grpc::Status::OK;
}

grpc::Status ModelsService::AddStereoExamples(grpc::ServerContext* ctx,
                                              const v1::AddStereoExamplesRequest* req,
                                              v1::AddStereoExamplesResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.AddStereoExamples");
  if (!ticket.ok()) return ticket.status();
  if (req->class_name().empty()) return Invalid("class_name: missing");
  if (grpc::Status st = CheckExampleCount(req->examples_size(), limits_); !st.ok()) return st;
  std::vector<StereoService::TrainingPair> pairs;
  int64_t pixels = 0;
  for (int i = 0; i < req->examples_size(); ++i) {
    if (ctx->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
    const std::string field = "examples[" + std::to_string(i) + "]";
    Result<StereoExampleFromWire> in =
        StereoExampleFromProto(req->examples(i), limits_.scan, field);
    if (!in.ok()) return ToGrpc(in.status());
    pixels += 2ll * in->pair.left.total();
    if (pixels > limits_.max_stereo_request_pixels) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          field + ": the request's images exceed " +
                              std::to_string(limits_.max_stereo_request_pixels) +
                              " pixels in total; send fewer pairs per call");
    }
    pairs.push_back({std::move(in->pair), std::move(in->mask), in->box});
  }
  Result<StereoService::AddSummary> summary = core_->stereo().AddExamples(req->class_name(), pairs);
  if (!summary.ok()) return ToGrpc(summary.status());
  for (size_t i = 0; i < summary->example_ids.size(); ++i) {
    MeasuredStereoExampleToProto(summary->example_ids[i], summary->examples[i],
                                 resp->add_examples());
  }
  resp->set_class_scale_m(summary->class_scale_m);
  resp->set_class_silhouette_scale_m(summary->class_silhouette_scale_m);
  return grpc::Status::OK;
}

}  // namespace silhouette

namespace silhouette {
namespace {

// Streams the file at `path` to the client in 1 MiB chunks.
grpc::Status SendFile(grpc::ServerContext* ctx, const std::string& path,
                      grpc::ServerWriter<v1::StoreFileChunk>* writer) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return grpc::Status(grpc::StatusCode::INTERNAL, "cannot read " + path);
  std::string buffer(1 << 20, '\0');
  while (in) {
    if (ctx->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    v1::StoreFileChunk chunk;
    chunk.set_data(buffer.data(), static_cast<size_t>(n));
    if (!writer->Write(chunk)) return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
  }
  return grpc::Status::OK;
}

// Writes the client's chunks into `path`, at most `max_bytes`; `first` gets the first
// chunk (for the fields besides its data). `what` names the call in errors.
template <typename Chunk>
grpc::Status ReceiveFile(grpc::ServerReader<Chunk>* reader, const std::string& path,
                         int64_t max_bytes, const std::string& what, Chunk* first) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return grpc::Status(grpc::StatusCode::INTERNAL, what + ": no scratch file");
  Chunk chunk;
  int64_t bytes = 0;
  bool any = false;
  while (reader->Read(&chunk)) {
    if (!any) *first = chunk;
    any = true;
    bytes += static_cast<int64_t>(chunk.data().size());
    if (bytes > max_bytes) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          what + ": more than " + std::to_string(max_bytes) + " bytes");
    }
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
  }
  if (bytes == 0) return Invalid(what + ": no data received");
  out.close();
  if (!out.good()) return grpc::Status(grpc::StatusCode::INTERNAL, what + ": write failed");
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ModelsService::BackupStore(grpc::ServerContext* ctx, const v1::BackupStoreRequest*,
                                        grpc::ServerWriter<v1::StoreFileChunk>* writer) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.BackupStore");
  if (!ticket.ok()) return ticket.status();
  const ScratchFile file(limits_.scratch_dir, "backup");
  // UNIMPLEMENTED on PostgreSQL (pg_dump backs it up), INTERNAL when the copy fails.
  if (Status s = core_->BackupStore(file.path()); !s.ok()) return ToGrpc(s.WithPrefix("backup"));
  return SendFile(ctx, file.path(), writer);
}

grpc::Status ModelsService::RestoreStore(grpc::ServerContext* ctx,
                                         grpc::ServerReader<v1::StoreFileChunk>* reader,
                                         v1::RestoreStoreResponse* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.RestoreStore");
  if (!ticket.ok()) return ticket.status();
  const ScratchFile file(limits_.scratch_dir, "restore");
  v1::StoreFileChunk first;
  const grpc::Status received =
      ReceiveFile(reader, file.path(), limits_.max_stream_bytes, "restore", &first);
  if (!received.ok()) return received;
  if (Status s = core_->RestoreStore(file.path()); !s.ok()) return ToGrpc(s);
  Result<std::vector<ClassInfo>> classes = core_->ListClasses();
  if (!classes.ok()) return ToGrpc(classes.status());
  resp->set_classes(static_cast<int>(classes->size()));
  int trained = 0;
  for (const ClassInfo& c : *classes) trained += c.active_version > 0;
  resp->set_trained_classes(trained);
  return grpc::Status::OK;
}

grpc::Status ModelsService::ExportClass(grpc::ServerContext* ctx, const v1::ExportClassRequest* req,
                                        grpc::ServerWriter<v1::StoreFileChunk>* writer) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.ExportClass");
  if (!ticket.ok()) return ticket.status();
  const ScratchFile file(limits_.scratch_dir, "export");
  if (Status s = core_->ExportClass(req->name(), file.path()); !s.ok()) return ToGrpc(s);
  return SendFile(ctx, file.path(), writer);
}

grpc::Status ModelsService::ImportClass(grpc::ServerContext* ctx,
                                        grpc::ServerReader<v1::ImportClassChunk>* reader,
                                        v1::ClassInfo* resp) {
  const CallGate::Ticket ticket = gate_->Admit(ctx, Scope::kAdmin, "Models.ImportClass");
  if (!ticket.ok()) return ticket.status();
  const ScratchFile file(limits_.scratch_dir, "import");
  v1::ImportClassChunk first;
  const grpc::Status received =
      ReceiveFile(reader, file.path(), limits_.max_stream_bytes, "import", &first);
  if (!received.ok()) return received;
  Result<ClassInfo> info = core_->ImportClass(file.path(), first.name());
  if (!info.ok()) return ToGrpc(info.status());
  FillClassInfo(*info, resp);
  return grpc::Status::OK;
}

}  // namespace silhouette
