// Runs the built `silhouette-eval range` on a handful of small scans with reduced
// counts and reads its tables.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"

namespace {

using silhouette::ReadScanFile;
using silhouette::Result;
using silhouette::Scan;
using silhouette::testing::BinaryRun;
using silhouette::testing::MarkdownCells;
using silhouette::testing::RunBuiltBinary;

// The built silhouette-eval with `args`, stdout captured.
BinaryRun RunEval(const std::string& args) { return RunBuiltBinary("silhouette-eval", args); }

double Number(const std::string& cell) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() ? -1e9 : v;
}

// The table rows (lines starting "|", the separator left out) after the line that contains
// `heading`, up to the next blank line after them.
std::vector<std::vector<std::string>> TableAfter(const std::string& text,
                                                 const std::string& heading) {
  std::vector<std::vector<std::string>> rows;
  const size_t at = text.find(heading);
  if (at == std::string::npos) return rows;
  std::istringstream lines(text.substr(at));
  std::string line;
  bool in_table = false;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (line.rfind("|", 0) == 0) {
      in_table = true;
      if (line.find("---") == std::string::npos) rows.push_back(MarkdownCells(line));
    } else if (in_table) {
      break;
    }
  }
  if (!rows.empty()) rows.erase(rows.begin());  // the header
  return rows;
}

TEST(RangeCommandTest, SmallRunPrintsEveryTableWithNumbersInRange) {
  const std::string tmp =
      std::filesystem::temp_directory_path() / ("silhouette_range_" + std::to_string(getpid()));
  std::filesystem::create_directories(tmp);
  const BinaryRun run = RunEval(
      "range --data " + std::string(SILHOUETTE_SHARED_DATA) +
      " --points-per-line 181 --lines 250 --objects 4 --train-positives 12 --train-negatives 30 "
      "--test-positives 4 --test-negatives 20 --detection-scans 2 --basis-sizes 1,4 "
      "--cut-fractions 0,0.5 --floor-scans 1 --threads 2 --output " +
      tmp + "/out.md --plot-dir " + tmp);
  ASSERT_EQ(run.exit_code, 0) << run.out;

  // Table 1 summary: six descriptors and c7, AUC and accuracy in [0, 1].
  const auto t1 = TableAfter(run.out, "### Table 1: per descriptor");
  ASSERT_EQ(t1.size(), 8u) << run.out;  // with c7 and c7 without eigen_css
  std::set<std::string> names;
  for (const auto& row : t1) {
    ASSERT_EQ(row.size(), 11u);
    names.insert(row[0]);
    for (int c : {4, 5, 6}) {
      EXPECT_GE(Number(row[c]), 0) << row[0];
      EXPECT_LE(Number(row[c]), 1) << row[0];
    }
    EXPECT_GE(Number(row[1]), 0) << row[0];  // ms per contour
  }
  EXPECT_TRUE(names.count("eigen_css") && names.count("combined c7")) << run.out;

  // Every kernel: 18 rows, exactly one CV choice per descriptor, CV AUC in [0, 1].
  const auto all = TableAfter(run.out, "### Table 1, every kernel");
  ASSERT_EQ(all.size(), 18u) << run.out;
  std::set<std::string> chosen;
  for (const auto& row : all) {
    if (row[1].find('*') != std::string::npos) {
      EXPECT_TRUE(chosen.insert(row[0]).second);
    }
    EXPECT_GE(Number(row[2]), 0);
    EXPECT_LE(Number(row[2]), 1);
  }
  EXPECT_EQ(chosen.size(), 6u);

  // Table 2: tp out of 2 scans, fp >= 0, for 6 descriptors and the two c7 rows.
  const auto t2 = TableAfter(run.out, "### Table 2");
  ASSERT_EQ(t2.size(), 8u) << run.out;
  for (const auto& row : t2) {
    int tp = -1, scans = -1;
    ASSERT_EQ(std::sscanf(row[1].c_str(), "%d/%d", &tp, &scans), 2) << row[1];
    EXPECT_EQ(scans, 2);
    EXPECT_GE(tp, 0);
    EXPECT_LE(tp, 2);
    EXPECT_GE(Number(row[2]), 0);
  }
  const auto stages = TableAfter(run.out, "| stage (Detector::Run StageTimes)");
  EXPECT_GE(stages.size(), 5u) << run.out;

  // Fig. 8: two basis sizes with an AUC each.
  const auto f8 = TableAfter(run.out, "### Fig. 8");
  ASSERT_EQ(f8.size(), 1u) << run.out;
  ASSERT_EQ(f8[0].size(), 3u);
  for (int c : {1, 2}) {
    EXPECT_GE(Number(f8[0][c]), 0);
    EXPECT_LE(Number(f8[0][c]), 1);
  }

  // Fig. 9: shares in [0, 1] for two cuts, from below and from above.
  for (const char* dir : {"Cut from below:", "Cut from above:"}) {
    const auto f9 = TableAfter(run.out, dir);
    ASSERT_EQ(f9.size(), 8u) << run.out;
    for (const auto& row : f9) {
      ASSERT_EQ(row.size(), 4u);
      for (int c : {1, 2}) {
        EXPECT_GE(Number(row[c]), 0);
        EXPECT_LE(Number(row[c]), 1);
      }
    }
  }

  // Floor section: three generated floor shapes, one scan each, and the SemanticKITTI
  // scan with two labellers, then the two reference rows; P, R, F1 in [0, 1].
  const auto floor = TableAfter(run.out, "### Floor labelling against ground truth");
  ASSERT_EQ(floor.size(), 7u) << run.out;
  for (size_t i = 0; i < 5; ++i) {
    ASSERT_EQ(floor[i].size(), 12u);
    EXPECT_EQ(Number(floor[i][2]), 1) << floor[i][0];  // scans
    for (int c : {7, 8, 9}) {
      EXPECT_GE(Number(floor[i][c]), 0) << floor[i][0];
      EXPECT_LE(Number(floor[i][c]), 1) << floor[i][0];
    }
  }
  EXPECT_EQ(floor[3][1], "KittiHdl64()");
  EXPECT_EQ(floor[5][1], "Patchwork++");

  std::ifstream written(tmp + "/out.md");
  std::stringstream file;
  file << written.rdbuf();
  EXPECT_EQ(file.str(), run.out);
  for (const char* png : {"range_roc.png", "range_roc_zoom.png", "range_fig8_basis.png",
                          "range_fig9_below.png", "range_fig9_above.png"}) {
    EXPECT_GT(std::filesystem::file_size(tmp + "/" + png), 1000u) << png;
  }
  std::filesystem::remove_all(tmp);
}

TEST(RangeCommandTest, WildTestSplitFewShotPrintsTheHeadline) {
  const BinaryRun run =
      RunEval("range --data " + std::string(SILHOUETTE_SHARED_DATA) +
              " --points-per-line 181 --lines 250 --objects 4 --protocol wild --split test "
              "--train-scans 6 --test-positives 3 --test-negatives 15 --detection-scans 2 "
              "--no-basis-sweep --no-occlusion --no-floor --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto headline = TableAfter(run.out, "### Headline");
  ASSERT_EQ(headline.size(), 1u) << run.out;
  ASSERT_EQ(headline[0].size(), 7u);
  EXPECT_EQ(headline[0][0], "wild");
  EXPECT_EQ(headline[0][1], "test");
  for (int c : {2, 3}) {
    EXPECT_GE(Number(headline[0][c]), 0) << headline[0][c];
    EXPECT_LE(Number(headline[0][c]), 1) << headline[0][c];
  }
  int found = -1, scans = -1;
  ASSERT_EQ(std::sscanf(headline[0][4].c_str(), "%d/%d", &found, &scans), 2) << headline[0][4];
  EXPECT_EQ(scans, 2);
  ASSERT_EQ(std::sscanf(headline[0][6].c_str(), "%d/%d", &found, &scans), 2) << headline[0][6];
  EXPECT_EQ(scans, 2);
  EXPECT_NE(run.out.find("Training: 6 scans (few-shot: --train-scans 6)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("meshes of role test-test"), std::string::npos) << run.out;
}

TEST(RangeCommandTest, Lidar64SmallRunPrintsTheHeadlineAndPersonsByRange) {
  const BinaryRun run =
      RunEval("range --data " + std::string(SILHOUETTE_SHARED_DATA) +
              " --sensor lidar64 --train-scans 4 --test-positives 3 --test-negatives 15 "
              "--detection-scans 4 --no-basis-sweep --no-occlusion --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("protocol paper, split dev, sensor lidar64"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("64 x 2048"), std::string::npos) << run.out;
  const auto headline = TableAfter(run.out, "### Headline");
  ASSERT_EQ(headline.size(), 1u) << run.out;
  ASSERT_EQ(headline[0].size(), 7u);
  for (int c : {2, 3}) {
    EXPECT_GE(Number(headline[0][c]), 0) << headline[0][c];
    EXPECT_LE(Number(headline[0][c]), 1) << headline[0][c];
  }
  int found = -1, scans = -1;
  ASSERT_EQ(std::sscanf(headline[0][4].c_str(), "%d/%d", &found, &scans), 2) << headline[0][4];
  EXPECT_EQ(scans, 4);
  EXPECT_GE(found, 0);
  EXPECT_GE(Number(headline[0][5]), 0);  // false positives
  // Persons by range: 5 m bins, none beyond the lidar's 15 m; they add up to the scans
  // and to the persons found.
  const auto by_range = TableAfter(run.out, "c7 persons found by range");
  ASSERT_GE(by_range.size(), 1u) << run.out;
  ASSERT_LE(by_range.size(), 3u) << run.out;
  int sum_scans = 0, sum_found = 0;
  for (const auto& row : by_range) {
    ASSERT_EQ(row.size(), 3u);
    sum_scans += static_cast<int>(Number(row[1]));
    sum_found += static_cast<int>(Number(row[2]));
    EXPECT_LE(Number(row[2]), Number(row[1])) << row[0];
  }
  EXPECT_EQ(sum_scans, 4);
  EXPECT_EQ(sum_found, found);
  // Table 2 over the 4 scans; no floor section for this sensor.
  const auto t2 = TableAfter(run.out, "### Table 2");
  ASSERT_EQ(t2.size(), 8u) << run.out;
  EXPECT_EQ(run.out.find("### Floor labelling against ground truth"), std::string::npos);
  EXPECT_NE(run.out.find("Floor section left out"), std::string::npos) << run.out;
}

TEST(RangeCommandTest, BadCountsAreRejected) {
  EXPECT_NE(RunEval("range --train-positives 0 --no-detection --no-basis-sweep").exit_code, 0);
  EXPECT_NE(RunEval("range --protocol friendly").exit_code, 0);
  EXPECT_NE(RunEval("range --split train").exit_code, 0);
  EXPECT_NE(RunEval("range --train-scans -1").exit_code, 0);
  EXPECT_NE(RunEval("range --sensor sonar").exit_code, 0);
  EXPECT_NE(RunEval("range --sensor lidar64 --outdoor-share 2").exit_code, 0);
}

// `range-scans` writes the evaluation's own scans: a readable organized PCD and one
// label per point, the person's cells 1, and the same bytes for the same seed.
TEST(RangeCommandTest, RangeScansWritesTheEvaluationsScansWithPersonLabels) {
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("silhouette_scans_" + std::to_string(getpid()));
  const std::string common = "range-scans --data " + std::string(SILHOUETTE_SHARED_DATA) +
                             " --split dev --stream test --protocol wild --count 2 --threads 2";
  const BinaryRun run = RunEval(common + " --out " + (tmp / "a").string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream lines(run.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("scan\tperson_model\t", 0), 0u) << line;
  std::vector<std::string> names;
  while (std::getline(lines, line)) {
    names.push_back(line.substr(0, line.find('\t')));
    EXPECT_NE(line.find("\tperson/"), std::string::npos) << line;
  }
  ASSERT_EQ(names.size(), 2u) << run.out;
  EXPECT_EQ(names[0], "dev-test-wild-1000000");
  EXPECT_EQ(names[1], "dev-test-wild-1000001");
  for (const std::string& name : names) {
    Result<Scan> scan = ReadScanFile((tmp / "a" / (name + ".pcd")).string());
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    EXPECT_EQ(scan->width, 361);
    EXPECT_EQ(scan->height, 500);
    std::ifstream labels(tmp / "a" / (name + ".labels"));
    int value = 0, count = 0, person = 0, person_valid = 0;
    while (labels >> value) {
      ASSERT_TRUE(value == 0 || value == 1) << value;
      ++count;
      person += value;
      // File order is the scan's row-major cell order (the writer's, read back as is).
      if (value == 1 && count - 1 < scan->size() && scan->IsValid(count - 1)) ++person_valid;
    }
    EXPECT_EQ(count, scan->size());
    EXPECT_GT(person, 100) << name;
    EXPECT_EQ(person_valid, person) << "a label 1 on a cell without a return: " << name;
  }
  ASSERT_EQ(RunEval(common + " --out " + (tmp / "b").string()).exit_code, 0);
  auto bytes = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (const char* suffix : {".pcd", ".labels"}) {
    EXPECT_EQ(bytes(tmp / "a" / (names[1] + suffix)), bytes(tmp / "b" / (names[1] + suffix)))
        << suffix;
  }
  std::filesystem::remove_all(tmp);
  EXPECT_NE(RunEval("range-scans --count 0 --out " + tmp.string()).exit_code, 0);
  EXPECT_NE(RunEval("range-scans --stream validation --out " + tmp.string()).exit_code, 0);
}

}  // namespace
