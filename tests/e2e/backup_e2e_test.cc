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
  const fs::path dir =
      fs::temp_directory_path() / ("silhouette_backup_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The first start imports the shipped class 'person'.
  testing::ServerProcess server((dir / "store.db").string(), {});
  ASSERT_TRUE(server.ok()) << server.log();
  const std::string cli = "--server " + server.address() + " ";
  auto run = [&](const std::string& args) {
    return testing::RunBuiltBinary("silhouette", cli + args, true);
  };
  const std::string backup = (dir / "backup.db").string();

  testing::BinaryRun r = run("store backup '" + backup + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(backup));
  r = run("store backup '" + backup + "'");
  EXPECT_NE(r.exit_code, 0) << r.out;  // an existing file is never overwritten

  // After the backup: the shipped class is deleted and another one made.
  ASSERT_EQ(run("class delete person").exit_code, 0);
  ASSERT_EQ(run("class create chair").exit_code, 0);
  const std::string sample = std::string(SILHOUETTE_SOURCE_DIR) + "/samples/person_scene.pcd";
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

// The "person" line of `silhouette recognize`'s table, with the class name cut off.
std::string DetectionLine(const std::string& out, const std::string& cls) {
  const size_t at = out.find("\n" + cls + " ");
  if (at == std::string::npos) return "";
  const size_t end = out.find('\n', at + 1);
  return out.substr(at + 1 + cls.size(), end - at - 1 - cls.size());
}

TEST(BackupE2eTest, ExportedClassImportsIntoAnotherServerAndRecognisesTheSame) {
  const fs::path dir =
      fs::temp_directory_path() / ("silhouette_export_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A small class of a user's own (the README's worked example: six generated scans),
  // so that retraining it on b stays quick; the shipped class holds thousands of contours.
  testing::ServerProcess a((dir / "a.db").string(), {"--no-seed-class"});
  ASSERT_TRUE(a.ok()) << a.log();
  testing::ServerProcess b((dir / "b.db").string(), {"--no-seed-class"});
  ASSERT_TRUE(b.ok()) << b.log();
  auto on = [&](const testing::ServerProcess& s, const std::string& args) {
    return testing::RunBuiltBinary("silhouette", "--server " + s.address() + " " + args, true);
  };
  std::string scans;
  for (int i = 0; i < 7; ++i) {
    const std::string scan = (dir / ("s" + std::to_string(i) + ".pcd")).string();
    ASSERT_EQ(
        testing::RunBuiltBinary("silhouette-sim", "demo --index " + std::to_string(i) +
                                                      " --seed 77 --indices --out '" + scan + "'")
            .exit_code,
        0);
    if (i < 6) scans += " '" + scan + "'";
  }
  ASSERT_EQ(on(a, "class create person").exit_code, 0);
  // Exit 1: a scan whose person is not one object was refused; the others are stored.
  testing::BinaryRun r = on(a, "examples add person" + scans + " --indices auto");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  r = on(a, "train person --descriptor geometric_hu --descriptor border_signature");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string file = (dir / "person.class").string();
  const std::string sample = (dir / "s6.pcd").string();  // not a training scan

  r = on(a, "class export person '" + file + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(on(a, "class export person '" + file + "'").exit_code, 1);  // never overwritten
  EXPECT_EQ(on(a, "class export nobody '" + (dir / "x").string() + "'").exit_code, 2 + 5);
  EXPECT_FALSE(fs::exists(dir / "x"));

  r = on(b, "class import '" + file + "' --as walker");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("walker"), std::string::npos) << r.out;
  // The same model gives the same detection, at once (no training on b).
  const testing::BinaryRun ra = on(a, "recognize '" + sample + "'");
  const testing::BinaryRun rb = on(b, "recognize '" + sample + "'");
  ASSERT_EQ(ra.exit_code, 0) << ra.out;
  ASSERT_EQ(rb.exit_code, 0) << rb.out;
  const std::string line_a = DetectionLine(ra.out, "person");
  ASSERT_FALSE(line_a.empty()) << ra.out;
  EXPECT_EQ(DetectionLine(rb.out, "walker"), line_a) << rb.out;
  // Its examples came along: b can retrain the class.
  r = on(b, "train walker --descriptor geometric_hu --descriptor border_signature");
  EXPECT_EQ(r.exit_code, 0) << r.out;

  // A name taken, and a file that is not a class file, are refused; b keeps its class.
  EXPECT_EQ(on(b, "class import '" + file + "' --as walker").exit_code, 2 + 6);
  ASSERT_EQ(on(a, "class create chair").exit_code, 0);
  ASSERT_EQ(on(a, "store backup '" + (dir / "more.db").string() + "'").exit_code, 0);
  r = on(b, "class import '" + (dir / "more.db").string() + "'");
  EXPECT_EQ(r.exit_code, 2 + 3) << r.out;  // two classes: a backup, not a class file
  std::ofstream((dir / "garbage").string()) << "not a store\n";
  EXPECT_EQ(on(b, "class import '" + (dir / "garbage").string() + "'").exit_code, 2 + 3);
  r = on(b, "class list");
  EXPECT_NE(("\n" + r.out).find("\nwalker "), std::string::npos) << r.out;
  EXPECT_EQ(("\n" + r.out).find("\nperson "), std::string::npos) << r.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace silhouette
