#include "server/core/seed_class.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "server/core/json_log.h"
#include "server/core/scratch_file.h"

namespace silhouette {

Status ImportSeedClassIfEmpty(ServiceCore& core, const std::string& class_file) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassInfo> classes, core.ListClasses());
  if (!classes.empty()) return Status::Ok();
  if (!std::filesystem::exists(class_file)) {
    return Status::NotFound("seed class file " + class_file + " does not exist");
  }
  const auto start = std::chrono::steady_clock::now();
  // Imported from a private copy: opening a store sets up (or migrates) its file, and the
  // shipped file may sit where the server cannot write (an image's /usr/local/share).
  const ScratchFile copy("", "seed");
  std::error_code ec;
  if (!std::filesystem::copy_file(class_file, copy.path(), ec)) {
    return Status::FailedPrecondition("seed class file " + class_file + " cannot be copied to " +
                                      copy.path() + ": " + ec.message());
  }
  SILHOUETTE_ASSIGN_OR_RETURN(ClassInfo info, core.ImportClass(copy.path(), ""));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  spdlog::info(
      "\"event\":\"seed_class_imported\",\"class\":\"{}\",\"file\":\"{}\",\"examples\":{},"
      "\"version\":{},\"ms\":{:.0f}",
      JsonEscape(info.name), JsonEscape(class_file), info.num_examples, info.active_version, ms);
  return Status::Ok();
}

}  // namespace silhouette
