#include "client/class_commands.h"

#include <cstdio>
#include <ctime>
#include <filesystem>

#include "client/file_transfer.h"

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

void PrintClass(const v1::ClassInfo& c) {
  std::printf("%-20s version %-3lld examples %-4d contours +%d/-%d  cv_auc %.4f  %s\n",
              c.name().c_str(), static_cast<long long>(c.active_version()), c.num_examples(),
              c.num_positive_contours(), c.num_negative_contours(), c.cv_auc(),
              c.description().c_str());
  if (c.target_fp_rate() > 0) {
    std::printf(
        "    decision calibrated for %.2f %% false positives per candidate: expected "
        "recall %.1f %%\n",
        100 * c.target_fp_rate(), 100 * c.expected_recall());
  }
  if (c.num_stereo_examples() > 0) {
    std::printf("    stereo: %d pairs, silhouette scale %.3f m, trainD %.3f m\n",
                c.num_stereo_examples(), c.stereo_silhouette_scale_m(), c.stereo_scale_m());
  }
  for (const auto& m : c.models()) PrintDescriptorModel(m);
}

ClassCommands::ClassCommands(CLI::App& app) {
  class_ = app.add_subcommand("class", "Manage object classes");
  class_->require_subcommand(1);
  create_ = class_->add_subcommand("create", "Create a class");
  create_->add_option("NAME", name_)->required();
  create_->add_option("--description", description_);
  list_ = class_->add_subcommand("list", "List classes");
  get_ = class_->add_subcommand("get", "Show one class and its active model");
  get_->add_option("NAME", name_)->required();
  delete_ = class_->add_subcommand("delete", "Delete a class with its examples and models");
  delete_->add_option("NAME", name_)->required();
  export_ = class_->add_subcommand(
      "export", "Write one class (examples, stereo examples, active model) to a file");
  export_->add_option("NAME", name_)->required();
  export_->add_option("FILE", file_, "Class file to write (must not exist)")->required();
  import_ = class_->add_subcommand("import",
                                   "Add a class from a file `class export` wrote, model included");
  import_->add_option("FILE", file_, "Class file")->required()->check(CLI::ExistingFile);
  import_->add_option("--as", name_, "Store it under this name (default: its own)");
  versions_ =
      class_->add_subcommand("versions", "List a class's stored model versions, oldest first");
  versions_->add_option("NAME", name_)->required();
  activate_ = class_->add_subcommand(
      "activate", "Serve a stored model version of a class (roll back or forward)");
  activate_->add_option("NAME", name_)->required();
  activate_->add_option("VERSION", version_, "A version `class versions` lists")
      ->required()
      ->check(CLI::PositiveNumber);
}

int ClassCommands::Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const {
  auto models = v1::Models::NewStub(channel);
  if (versions_->parsed()) return Versions(g, models.get());
  if (activate_->parsed()) return Activate(g, models.get());
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  if (export_->parsed()) {
    if (std::filesystem::exists(file_)) {
      return Fail(Status::InvalidArgument(file_ + ": exists (not overwritten)"));
    }
    v1::ExportClassRequest req;
    req.set_name(name_);
    int64_t bytes = 0;
    const grpc::Status s = DownloadFile(file_, models->ExportClass(&ctx, req), &bytes);
    if (!s.ok()) return Fail(s);
    std::printf("exported class %s to %s (%lld bytes)\n", name_.c_str(), file_.c_str(),
                static_cast<long long>(bytes));
    return 0;
  }
  if (import_->parsed()) {
    v1::ClassInfo resp;
    auto writer = models->ImportClass(&ctx, &resp);
    v1::ImportClassChunk first;
    first.set_name(name_);
    const grpc::Status s = UploadFile(file_, first, writer.get());
    if (!s.ok()) return Fail(s);
    g.json ? PrintJson(resp) : PrintClass(resp);
    return 0;
  }
  if (list_->parsed()) {
    v1::ListClassesResponse resp;
    const grpc::Status s = models->ListClasses(&ctx, v1::ListClassesRequest(), &resp);
    if (!s.ok()) return Fail(s);
    if (g.json) {
      PrintJson(resp);
    } else {
      for (const auto& c : resp.classes()) PrintClass(c);
      if (resp.classes_size() == 0) std::printf("(no classes)\n");
    }
    return 0;
  }
  if (delete_->parsed()) {
    v1::DeleteClassRequest req;
    req.set_name(name_);
    v1::DeleteClassResponse resp;
    const grpc::Status s = models->DeleteClass(&ctx, req, &resp);
    if (!s.ok()) return Fail(s);
    g.json ? PrintJson(resp) : (void)std::printf("deleted %s\n", name_.c_str());
    return 0;
  }
  v1::ClassInfo resp;
  grpc::Status s;
  if (create_->parsed()) {
    v1::CreateClassRequest req;
    req.set_name(name_);
    req.set_description(description_);
    s = models->CreateClass(&ctx, req, &resp);
  } else {  // get
    v1::GetClassRequest req;
    req.set_name(name_);
    s = models->GetClass(&ctx, req, &resp);
  }
  if (!s.ok()) return Fail(s);
  g.json ? PrintJson(resp) : PrintClass(resp);
  return 0;
}

int ClassCommands::Activate(const GlobalFlags& g, v1::Models::Stub* models) const {
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  v1::ActivateVersionRequest req;
  req.set_name(name_);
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

int ClassCommands::Versions(const GlobalFlags& g, v1::Models::Stub* models) const {
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  v1::ListVersionsRequest req;
  req.set_name(name_);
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
