// The gRPC front end: translates silhouette.v1 messages to ServiceCore calls and back
// (after Triton: no geometry or SQL here). Thread-safe as ServiceCore is.
#pragma once

#include <grpcpp/grpcpp.h>

#include "proto/convert.h"
#include "proto/stereo_convert.h"
#include "server/core/service_core.h"
#include "server/grpc/call_gate.h"
#include "server/grpc/service_metrics.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {

struct FrontEndLimits {
  // Scans, and the images of stereo pairs (max_image_pixels).
  ConvertLimits scan;
  // Largest total of streamed scan bytes accepted by RecognizeScanStream.
  int64_t max_stream_bytes = 512ll << 20;
  // Largest total of decoded pixels over the images of one AddStereoExamples call
  // (RESOURCE_EXHAUSTED beyond): 64 Mi pixels (192 MiB as BGR) holds 100 VGA pairs, or
  // two pairs at the per-image limit; a PNG-packed request of a few MiB cannot make the
  // server allocate gigabytes.
  int64_t max_stereo_request_pixels = 64ll << 20;
  // Most examples in one AddExamples or AddStereoExamples call (RESOURCE_EXHAUSTED
  // beyond, before any is read): each is measured and stored in one transaction, and
  // 1000 (~minutes of work) bounds what one call holds.
  int max_examples_per_request = 1000;
  // Folder for the temporary files of BackupStore / RestoreStore (empty: the system's
  // temp folder); RestoreStore accepts at most max_stream_bytes.
  std::string scratch_dir;
};

class RecognitionService final : public v1::Recognition::Service {
 public:
  // `gate` admits every call (CallGate); `metrics` (may be null) counts stages and
  // detections. Both must outlive the service.
  RecognitionService(ServiceCore* core, FrontEndLimits limits, CallGate* gate,
                     ServiceMetrics* metrics = nullptr)
      : core_(core), limits_(limits), gate_(gate), metrics_(metrics) {}

  grpc::Status RecognizeScan(grpc::ServerContext* ctx, const v1::RecognizeScanRequest* req,
                             v1::RecognizeScanResponse* resp) override;
  grpc::Status RecognizeScanStream(grpc::ServerContext* ctx,
                                   grpc::ServerReader<v1::RecognizeScanChunk>* reader,
                                   v1::RecognizeScanResponse* resp) override;
  grpc::Status RecognizeStereo(grpc::ServerContext* ctx, const v1::RecognizeStereoRequest* req,
                               v1::RecognizeStereoResponse* resp) override;

 private:
  // Recognises a converted scan (or answers its conversion's error).
  grpc::Status Recognize(grpc::ServerContext* ctx, const Result<ScanFromWire>& scan,
                         const v1::RecognizeOptions& options, v1::RecognizeScanResponse* resp);
  ServiceCore* core_;
  FrontEndLimits limits_;
  CallGate* gate_;
  ServiceMetrics* metrics_;
};

class ModelsService final : public v1::Models::Service {
 public:
  ModelsService(ServiceCore* core, FrontEndLimits limits, CallGate* gate,
                ServiceMetrics* metrics = nullptr)
      : core_(core), limits_(limits), gate_(gate), metrics_(metrics) {}

  grpc::Status CreateClass(grpc::ServerContext*, const v1::CreateClassRequest* req,
                           v1::ClassInfo* resp) override;
  grpc::Status ListClasses(grpc::ServerContext*, const v1::ListClassesRequest*,
                           v1::ListClassesResponse* resp) override;
  grpc::Status GetClass(grpc::ServerContext*, const v1::GetClassRequest* req,
                        v1::ClassInfo* resp) override;
  grpc::Status DeleteClass(grpc::ServerContext*, const v1::DeleteClassRequest* req,
                           v1::DeleteClassResponse*) override;
  grpc::Status AddExamples(grpc::ServerContext* ctx, const v1::AddExamplesRequest* req,
                           v1::AddExamplesResponse* resp) override;
  grpc::Status TrainClass(grpc::ServerContext* ctx, const v1::TrainClassRequest* req,
                          grpc::ServerWriter<v1::TrainProgress>* writer) override;
  // All pairs are measured before any is stored: one bad pair stores nothing.
  grpc::Status ListVersions(grpc::ServerContext* ctx, const v1::ListVersionsRequest* req,
                            v1::ListVersionsResponse* resp) override;
  grpc::Status ActivateVersion(grpc::ServerContext* ctx, const v1::ActivateVersionRequest* req,
                               v1::ClassInfo* resp) override;
  grpc::Status GetClassStatistics(grpc::ServerContext* ctx,
                                  const v1::GetClassStatisticsRequest* req,
                                  v1::GetClassStatisticsResponse* resp) override;
  grpc::Status AddStereoExamples(grpc::ServerContext* ctx, const v1::AddStereoExamplesRequest* req,
                                 v1::AddStereoExamplesResponse* resp) override;
  // Through a temporary file beside the store (or in the system's temp folder for an
  // in-memory store), removed afterwards.
  grpc::Status BackupStore(grpc::ServerContext* ctx, const v1::BackupStoreRequest* req,
                           grpc::ServerWriter<v1::StoreFileChunk>* writer) override;
  grpc::Status RestoreStore(grpc::ServerContext* ctx,
                            grpc::ServerReader<v1::StoreFileChunk>* reader,
                            v1::RestoreStoreResponse* resp) override;
  // One class as a file, through a temporary file like BackupStore / RestoreStore.
  grpc::Status ExportClass(grpc::ServerContext* ctx, const v1::ExportClassRequest* req,
                           grpc::ServerWriter<v1::StoreFileChunk>* writer) override;
  grpc::Status ImportClass(grpc::ServerContext* ctx,
                           grpc::ServerReader<v1::ImportClassChunk>* reader,
                           v1::ClassInfo* resp) override;

 private:
  void FillClassInfo(const ClassInfo& info, v1::ClassInfo* out) const;
  ServiceCore* core_;
  FrontEndLimits limits_;
  CallGate* gate_;
  ServiceMetrics* metrics_;
};

// Fills the wire form of one trained descriptor model.
void DescriptorModelToProto(const DescriptorModel& model, v1::DescriptorModelInfo* out);

}  // namespace silhouette
