// Online backup and restore of the model store through the CLI and the server (issue
// 6): a backup taken while serving restores the classes it held, the restored models
// are served at once, and a file that is not a store is refused with nothing changed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;

TEST(BackupE2eTest, BackupWhileServingThenRestoreBringsBackTheClassesAndTheirModels) {
  const fs::path dir = fs::temp_directory_path() / ("silhouette_backup_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The first start seeds and trains the demo class 'person'.
  testing::ServerProcess server((dir / "store.db").string(), {});
  ASSERT_TRUE(server.ok()) << server.log();
  const std::string cli = "--server " + server.address() + " ";
  auto run = [&](const std::string& args) { return testing::RunBuiltBinary("silhouette", cli + args, true); };
  const std::string backup = (dir / "backup.db").string();

  testing::BinaryRun r = run("store backup '" + backup + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(backup));
  r = run("store backup '" + backup + "'");
  EXPECT_NE(r.exit_code, 0) << r.out;  // an existing file is never overwritten

  // After the backup: the demo class is deleted and another one made.
  ASSERT_EQ(run("class delete person").exit_code, 0);
  ASSERT_EQ(run("class create chair").exit_code, 0);
  const std::string sample = std::string(SILHOUETTE_SOURCE_DIR) + "/samples/demo_scene.pcd";
  r = run("recognize '" + sample + "'");
  EXPECT_NE(r.out.find(" 0 detections"), std::string::npos) << r.out;  // no trained class left

  r = run("store restore '" + backup + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("1 classes, 1 trained"), std::string::npos) << r.out;
  r = run("class list");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("person"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("chair"), std::string::npos) << r.out;
  r = run("recognize '" + sample + "'");  // the restored model is served at once
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find(" 0 detections"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("person"), std::string::npos) << r.out;

  // A file that is not a store: INVALID_ARGUMENT (exit 2 + 3), and the store is intact.
  const std::string garbage = (dir / "garbage.db").string();
  std::ofstream(garbage) << "definitely not SQLite\n";
  r = run("store restore '" + garbage + "'");
  EXPECT_EQ(r.exit_code, 2 + 3) << r.out;
  r = run("class list");
  EXPECT_NE(r.out.find("person"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace silhouette
