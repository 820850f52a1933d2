#include "client/version_commands.h"

#include <cstdio>
#include <ctime>

#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {
namespace {

// "2026-12-25 06:01:02 UTC" for a time in ms since the epoch.
std::string UtcText(int64_t unix_ms) {
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

}  // namespace

VersionCommands::VersionCommands(CLI::App* cls) {
  versions_ = cls->add_subcommand("versions", "List a class's stored model versions, oldest first");
  versions_->add_option("NAME", class_name_)->required();
  activate_ = cls->add_subcommand("activate",
                                  "Serve a stored model version of a class (roll back or forward)");
  activate_->add_option("NAME", class_name_)->required();
  activate_->add_option("VERSION", version_, "A version `class versions` lists")
      ->required()
      ->check(CLI::PositiveNumber);
}

int VersionCommands::Run(const GlobalFlags& g,
                         const std::shared_ptr<grpc::Channel>& channel) const {
  auto models = v1::Models::NewStub(channel);
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  if (activate_->parsed()) {
    v1::ActivateVersionRequest req;
    req.set_name(class_name_);
    req.set_version(version_);
    v1::ClassInfo resp;
    const grpc::Status s = models->ActivateVersion(&ctx, req, &resp);
    if (!s.ok()) return Fail(s);
    if (g.json) {
      PrintJson(resp);
    } else {
      std::printf("class %s now serves version %lld (cv_auc %.4f)\n", resp.name().c_str(),
                  static_cast<long long>(resp.active_version()), resp.cv_auc());
    }
    return 0;
  }
  v1::ListVersionsRequest req;
  req.set_name(class_name_);
  v1::ListVersionsResponse resp;
  const grpc::Status s = models->ListVersions(&ctx, req, &resp);
  if (!s.ok()) return Fail(s);
  if (g.json) {
    PrintJson(resp);
    return 0;
  }
  for (const v1::ModelVersionInfo& v : resp.versions()) {
    std::printf("version %-4lld %s  %s cv_auc %.4f", static_cast<long long>(v.version()),
                UtcText(v.created_unix_ms()).c_str(), v.active() ? "active" : "      ", v.cv_auc());
    if (v.target_fp_rate() > 0) {
      std::printf("  calibrated for %.2f %% false positives (recall %.1f %%)",
                  100 * v.target_fp_rate(), 100 * v.expected_recall());
    }
    std::printf("\n");
    for (const auto& m : v.models()) PrintDescriptorModel(m);
  }
  return 0;
}

}  // namespace silhouette
