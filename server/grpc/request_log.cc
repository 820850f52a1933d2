#include "server/grpc/request_log.h"

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>

#include "server/grpc/service_metrics.h"

namespace silhouette {
namespace {

std::atomic<uint64_t> next_request_id{1};

class RequestLogInterceptor final : public grpc::experimental::Interceptor {
 public:
  RequestLogInterceptor(grpc::experimental::ServerRpcInfo* info, ServiceMetrics* metrics)
      : info_(info),
        metrics_(metrics),
        id_(next_request_id++),
        start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
              .count();
      const grpc::ServerContextBase* ctx = info_->server_context();
      const std::string peer = ctx ? ctx->peer() : "";
      spdlog::log(status.ok() ? spdlog::level::info : spdlog::level::warn,
                  "\"event\":\"rpc\",\"request_id\":{},\"method\":\"{}\",\"peer\":\"{}\","
                  "\"code\":{},\"ms\":{:.3f},\"error\":\"{}\"",
                  id_, JsonEscape(info_->method()), JsonEscape(peer),
                  static_cast<int>(status.error_code()), ms, JsonEscape(status.error_message()));
      if (metrics_ != nullptr) {
        metrics_->ObserveRpc(info_->method(), static_cast<int>(status.error_code()), ms / 1000);
      }
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
  ServiceMetrics* metrics_;
  uint64_t id_;
  std::chrono::steady_clock::time_point start_;
};

class RequestLogFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RequestLogFactory(ServiceMetrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RequestLogInterceptor(info, metrics_);
  }

 private:
  ServiceMetrics* metrics_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRequestLogInterceptor(
    ServiceMetrics* metrics) {
  return std::make_unique<RequestLogFactory>(metrics);
}

}  // namespace silhouette
