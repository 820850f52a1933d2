#include "client/store_commands.h"

#include <cstdio>
#include <filesystem>

#include "client/file_transfer.h"

namespace silhouette {

StoreCommands::StoreCommands(CLI::App& app) {
  store_ = app.add_subcommand("store", "Back up or restore the server's model store");
  store_->require_subcommand(1);
  backup_ =
      store_->add_subcommand("backup", "Copy the whole store, while it serves, into a new file");
  backup_->add_option("FILE", file_, "Backup file to write (must not exist)")->required();
  CLI::App* restore = store_->add_subcommand(
      "restore", "Replace the server's store by a backup file (checked before anything changes)");
  restore->add_option("FILE", file_, "Backup file")->required()->check(CLI::ExistingFile);
}

int StoreCommands::Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const {
  auto models = v1::Models::NewStub(channel);
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  if (backup_->parsed()) {
    if (std::filesystem::exists(file_)) {
      return Fail(Status::InvalidArgument(file_ + ": exists (not overwritten)"));
    }
    int64_t bytes = 0;
    const grpc::Status s =
        DownloadFile(file_, models->BackupStore(&ctx, v1::BackupStoreRequest()), &bytes);
    if (!s.ok()) return Fail(s);
    std::printf("backed up the store to %s (%lld bytes)\n", file_.c_str(),
                static_cast<long long>(bytes));
    return 0;
  }
  v1::RestoreStoreResponse resp;
  auto writer = models->RestoreStore(&ctx, &resp);
  const grpc::Status s = UploadFile(file_, v1::StoreFileChunk(), writer.get());
  if (!s.ok()) return Fail(s);
  if (g.json) {
    PrintJson(resp);
  } else {
    std::printf("restored the store from %s: %d classes, %d trained\n", file_.c_str(),
                resp.classes(), resp.trained_classes());
  }
  return 0;
}

}  // namespace silhouette
