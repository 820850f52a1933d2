// Runs the built `silhouette-eval range` on a handful of small scans with reduced
// counts and reads its tables, and `range-scans`: the known figures of each run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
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
using silhouette::testing::FiguresMatch;
using silhouette::testing::LinesStartingWith;
using silhouette::testing::RunBuiltBinary;
using silhouette::testing::TableFigures;

// The built silhouette-eval with `args`, stdout captured.
BinaryRun RunEval(const std::string& args) { return RunBuiltBinary("silhouette-eval", args); }

// The tables' columns without times (the headline: all; Table 1: name and kernel to test
// AUC of whole persons; Table 2: tp and fp).
const std::vector<int> kHeadlineFigures = {0, 1, 2, 3, 4, 5, 6};
const std::vector<int> kTable1Figures = {0, 2, 3, 4, 5, 6};
const std::vector<int> kTable2Figures = {0, 1, 2};

// The figures below are those of each test's command (seeded; the same with --threads 1
// and 2; timings left out). A change of the scene generation, the segmentation, the
// descriptors, the training or the scoring moves them: check the change, then update them.
TEST(RangeCommandTest, SmallRunPrintsEveryTableWithItsKnownFigures) {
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

  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Headline", kHeadlineFigures),
                           {"paper | dev | 0.9250 | 0.9250 | 0/2 | 2 | 2/2"}));
  EXPECT_NE(run.out.find("Training: 4 scans, three views each, 12 positive + 30 negative "
                         "contours, meshes of role train. Test: 5 other scans, meshes of role "
                         "dev-test, one view, 4 positive + 20 negative contours (0 of the "
                         "positives are fragments"),
            std::string::npos)
      << run.out;
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 1: per descriptor", kTable1Figures),
                           {
                               "geometric_hu | radial | 0.455 | 1.000 | 1.0000 | 1.0000",
                               "zernike | linear | 0.779 | 0.792 | 0.8125 | 0.8125",
                               "eigen_css | linear | 1.093 | 0.875 | 0.9875 | 0.9875",
                               "border_signature | radial | -0.833 | 0.500 | 0.8625 | 0.8625",
                               "art | linear | -0.092 | 0.708 | 0.7375 | 0.7375",
                               "orthogonal_art | radial | 0.517 | 0.708 | 0.6625 | 0.6625",
                               "combined c7 | - | 0.000 | 0.875 | 0.9250 | 0.9250",
                               "c7 without eigen_css | - | 0.000 | 0.750 | 0.8875 | 0.8875",
                           }));
  // Every kernel: CV AUC, threshold, test accuracy, AUC, AUC of whole persons, degenerate.
  EXPECT_TRUE(FiguresMatch(
      TableFigures(run.out, "### Table 1, every kernel", {0, 1, 2, 3, 4, 5, 6, 7}),
      {
          "geometric_hu | linear | 0.5333 | 6.408 | 0.833 | 0.9625 | 0.9625 | 0",
          "geometric_hu | polynomial | 0.6361 | 1.981 | 0.833 | 1.0000 | 1.0000 | 0",
          "geometric_hu | radial * | 0.7389 | 0.455 | 1.000 | 1.0000 | 1.0000 | 0",
          "zernike | linear * | 0.7778 | 0.779 | 0.792 | 0.8125 | 0.8125 | 0",
          "zernike | polynomial | 0.7139 | 0.614 | 0.750 | 0.7375 | 0.7375 | 0",
          "zernike | radial | 0.6750 | 0.646 | 0.833 | 0.8750 | 0.8750 | 0",
          "eigen_css | linear * | 0.9389 | 1.093 | 0.875 | 0.9875 | 0.9875 | 0",
          "eigen_css | polynomial | 0.5833 | -0.978 | 0.792 | 0.9500 | 0.9500 | 0",
          "eigen_css | radial | 0.9306 | 1.028 | 0.875 | 0.9750 | 0.9750 | 0",
          "border_signature | linear | 0.8778 | 0.560 | 0.792 | 0.8250 | 0.8250 | 0",
          "border_signature | polynomial | 0.9222 | -0.686 | 0.833 | 0.8000 | 0.8000 | 0",
          "border_signature | radial * | 0.9833 | -0.833 | 0.500 | 0.8625 | 0.8625 | 0",
          "art | linear * | 0.7083 | -0.092 | 0.708 | 0.7375 | 0.7375 | 0",
          "art | polynomial | 0.5944 | -0.840 | 0.750 | 0.6000 | 0.6000 | 0",
          "art | radial | 0.6972 | 0.169 | 0.750 | 0.7625 | 0.7625 | 0",
          "orthogonal_art | linear | 0.6250 | 7.700 | 0.833 | 0.6750 | 0.6750 | 0",
          "orthogonal_art | polynomial | 0.6389 | 1.434 | 0.833 | 0.4750 | 0.4750 | 0",
          "orthogonal_art | radial * | 0.6556 | 0.517 | 0.708 | 0.6625 | 0.6625 | 0",
      }));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 2", kTable2Figures),
                           {
                               "geometric_hu | 0/2 | 1",
                               "zernike | 1/2 | 3",
                               "eigen_css | 0/2 | 0",
                               "border_signature | 2/2 | 4",
                               "art | 0/2 | 4",
                               "orthogonal_art | 0/2 | 2",
                               "c7 | 0/2 | 2",
                               "c7 without eigen_css | 0/2 | 3",
                           }));
  EXPECT_TRUE(FiguresMatch(
      LinesStartingWith(run.out, "- scan "),
      {
          "- scan 0 (person/KatorLegaz__female-01-casual-clothing/female-01-casual-clothing.obj, "
          "1.70 m, 3.1 m away, 7 contours): MISSED; person candidate 1 (100 % person, holds 99 % "
          "of it, 1772 px, c7 margin -1.73) fp contour 2 (person 0 %, 1265 px, margin 0.82) fp "
          "contour 0 (person 0 %, 3546 px, margin 0.38)",
          "- scan 1 (person/Reallusion__holdingFemale01/holdingFemale01.obj, 1.67 m, 4.0 m away, "
          "6 contours): MISSED; person candidate 3 (100 % person, holds 98 % of it, 758 px, c7 "
          "margin -5.00)",
      }));
  // Every stage of Detector::Run has its time (the times themselves are not figures).
  EXPECT_EQ(TableFigures(run.out, "c7 row: Detector::Run", {0}),
            (std::vector<std::string>{
                "scan simulation (not in the paper)", "labelling", "rendering", "binarisation",
                "opening", "contours", "candidates", "features", "classification",
                "contour extraction (binarisation + opening + splitting + contours)"}));

  EXPECT_TRUE(
      FiguresMatch(TableFigures(run.out, "### Fig. 8", {0, 1, 2}), {"test AUC | 0.9000 | 1.0000"}));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "Cut from below:", {0, 1, 2, 3}),
                           {
                               "geometric_hu | 0.00 | 0.00 | 0 %",
                               "zernike | 0.50 | 0.00 | 0 %",
                               "eigen_css | 0.00 | 0.50 | 0 %",
                               "border_signature | 1.00 | 1.00 | 50 %",
                               "art | 0.00 | 0.50 | 0 %",
                               "orthogonal_art | 0.00 | 0.00 | 0 %",
                               "c7 | 0.00 | 0.00 | 0 %",
                               "c7 without eigen_css | 0.00 | 0.00 | 0 %",
                           }));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "Cut from above:", {0, 1, 2, 3}),
                           {
                               "geometric_hu | 0.00 | 1.00 | 0 %",
                               "zernike | 0.50 | 0.00 | 0 %",
                               "eigen_css | 0.00 | 0.00 | 0 %",
                               "border_signature | 1.00 | 1.00 | 50 %",
                               "art | 0.00 | 1.00 | 0 %",
                               "orthogonal_art | 0.00 | 1.00 | 0 %",
                               "c7 | 0.00 | 1.00 | 0 %",
                               "c7 without eigen_css | 0.00 | 1.00 | 0 %",
                           }));

  // Floor section: three generated floor shapes, one scan each, and the SemanticKITTI
  // scan with two labellers, then the two reference rows (all but ms/scan).
  EXPECT_TRUE(FiguresMatch(
      TableFigures(run.out, "### Floor labelling against ground truth",
                   {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}),
      {
          "generated, flat floor | Params{} (paper) | 1 | 45250 | 19138 | 288 | 168 | 0.9852 | "
          "0.9913 | 0.9882 | >= 0.980 met",
          "generated, tilted floor | Params{} (paper) | 1 | 45250 | 19977 | 195 | 161 | 0.9903 | "
          "0.9920 | 0.9912 | >= 0.980 met",
          "generated, uneven floor | Params{} (paper) | 1 | 45250 | 19674 | 209 | 165 | 0.9895 | "
          "0.9917 | 0.9906 | >= 0.980 met",
          "SemanticKITTI 000000 | KittiHdl64() | 1 | 123389 | 80733 | 957 | 1343 | 0.9883 | "
          "0.9836 | 0.9860 | >= 0.984 met",
          "SemanticKITTI 000000 | Params{} (paper) | 1 | 123389 | 78398 | 1245 | 3678 | 0.9844 | "
          "0.9552 | 0.9696 | -",
          "SemanticKITTI, same protocol | Patchwork++ | - | - | - | - | - | 0.991 | 0.978 | "
          "0.984 | -",
          "SemanticKITTI, same protocol | linefit ground segmentation | - | - | - | - | - | - | - "
          "| 0.852 | -",
      }));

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

TEST(RangeCommandTest, WildTestSplitFewShotPrintsItsKnownFigures) {
  const BinaryRun run =
      RunEval("range --data " + std::string(SILHOUETTE_SHARED_DATA) +
              " --points-per-line 181 --lines 250 --objects 4 --protocol wild --split test "
              "--train-scans 6 --test-positives 3 --test-negatives 15 --detection-scans 2 "
              "--no-basis-sweep --no-occlusion --no-floor --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  // Every test positive is a fragment: no whole person to rank (AUC 0).
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Headline", kHeadlineFigures),
                           {"wild | test | 0.7778 | 0.0000 | 0/2 | 0 | 2/2"}));
  EXPECT_NE(run.out.find("Training: 6 scans (few-shot: --train-scans 6), three views each, 11 "
                         "positive + 79 negative contours, meshes of role train. Test: 4 other "
                         "scans, meshes of role test-test, one view, 3 positive + 15 negative "
                         "contours (3 of the positives are fragments"),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("Detection scans' conditions: 0 of 2 persons 1.5 m or shorter, 1 "
                         "carrying an object, 0 touching a wall or an object, 0 more than 10 % "
                         "hidden (mean 2 %, largest 3 %), 2 rooms with a ceiling, floor tilt up "
                         "to 3.1 deg, scan pose not given."),
            std::string::npos)
      << run.out;
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 1: per descriptor", kTable1Figures),
                           {
                               "geometric_hu | linear | 0.351 | 0.833 | 0.5778 | 0.0000",
                               "zernike | radial | -0.002 | 0.833 | 0.7333 | 0.0000",
                               "eigen_css | linear | 13.757 | 0.833 | 0.6444 | 0.0000",
                               "border_signature | radial | -0.954 | 0.833 | 0.7111 | 0.0000",
                               "art | radial | 1.141 | 0.833 | 0.8444 | 0.0000",
                               "orthogonal_art | radial | -0.941 | 0.833 | 0.7778 | 0.0000",
                               "combined c7 | - | 0.000 | 0.833 | 0.7778 | 0.0000",
                               "c7 without eigen_css | - | 0.000 | 0.833 | 0.6000 | 0.0000",
                           }));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 2", kTable2Figures),
                           {
                               "geometric_hu | 1/2 | 0",
                               "zernike | 0/2 | 0",
                               "eigen_css | 0/2 | 0",
                               "border_signature | 2/2 | 0",
                               "art | 0/2 | 0",
                               "orthogonal_art | 0/2 | 0",
                               "c7 | 0/2 | 0",
                               "c7 without eigen_css | 0/2 | 0",
                           }));
  EXPECT_TRUE(FiguresMatch(
      LinesStartingWith(run.out, "- scan "),
      {
          "- scan 0 (person/Reallusion__holdingFemale02/holdingFemale02.obj, 1.66 m, 1.5 m away, "
          "4 contours): MISSED; person candidate 0 (99 % person, holds 96 % of it, 6938 px, c7 "
          "margin -21.69)",
          "- scan 1 (person/KatorLegaz__male-01-suit/male-01-suit.obj, 1.85 m, 2.3 m away, "
          "carrying, 3 % hidden, 6 contours): MISSED; person candidate 0 (96 % person, holds 99 "
          "% of it, 3406 px, c7 margin -26.40)",
      }));
}

TEST(RangeCommandTest, Lidar64SmallRunPrintsItsKnownFigures) {
  const BinaryRun run =
      RunEval("range --data " + std::string(SILHOUETTE_SHARED_DATA) +
              " --sensor lidar64 --train-scans 4 --test-positives 3 --test-negatives 15 "
              "--detection-scans 4 --no-basis-sweep --no-occlusion --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("protocol paper, split dev, sensor lidar64"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("64 x 2048"), std::string::npos) << run.out;
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Headline", kHeadlineFigures),
                           {"paper | dev | 0.9778 | 0.9778 | 3/4 | 0 | 4/4"}));
  EXPECT_NE(run.out.find("Training: 4 scans (few-shot: --train-scans 4), three views each, 12 "
                         "positive + 113 negative contours, meshes of role train. Test: 3 other "
                         "scans, meshes of role dev-test, one view, 3 positive + 15 negative "
                         "contours (0 of the positives are fragments"),
            std::string::npos)
      << run.out;
  // Persons by range: 5 m bins, none beyond the lidar's 15 m.
  EXPECT_NE(run.out.find("c7 persons found by range (2 of 4 detection scans outdoors)"),
            std::string::npos)
      << run.out;
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "c7 persons found by range", {0, 1, 2}),
                           {"0-5 m | 3 | 2", "5-10 m | 0 | 0", "10-15 m | 1 | 1"}));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 1: per descriptor", kTable1Figures),
                           {
                               "geometric_hu | linear | 0.446 | 1.000 | 1.0000 | 1.0000",
                               "zernike | radial | -0.397 | 0.833 | 0.8444 | 0.8444",
                               "eigen_css | radial | 0.371 | 0.944 | 1.0000 | 1.0000",
                               "border_signature | radial | -0.393 | 0.889 | 0.6444 | 0.6444",
                               "art | radial | -0.350 | 0.833 | 0.9556 | 0.9556",
                               "orthogonal_art | radial | -0.881 | 0.833 | 0.9333 | 0.9333",
                               "combined c7 | - | 0.000 | 0.889 | 0.9778 | 0.9778",
                               "c7 without eigen_css | - | 0.000 | 0.833 | 0.9556 | 0.9556",
                           }));
  EXPECT_TRUE(FiguresMatch(TableFigures(run.out, "### Table 2", kTable2Figures),
                           {
                               "geometric_hu | 3/4 | 2",
                               "zernike | 3/4 | 2",
                               "eigen_css | 0/4 | 0",
                               "border_signature | 3/4 | 2",
                               "art | 3/4 | 3",
                               "orthogonal_art | 1/4 | 2",
                               "c7 | 3/4 | 0",
                               "c7 without eigen_css | 3/4 | 1",
                           }));
  EXPECT_TRUE(FiguresMatch(
      LinesStartingWith(run.out, "- scan "),
      {"- scan 3 (person/Scopia__mannequinMale/mannequinMale.obj, 1.88 m, 2.9 m away, 15 "
       "contours): MISSED; person candidate 6 (100 % person, holds 100 % of it, 2498 px, c7 "
       "margin -2.12)"}));
  // No floor section for this sensor.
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
// label per point, the person's cells 1, and the same bytes for the same seed. Known
// figures: the command below (seeded; --threads 1 alike), the table it prints and, per
// scan, the cells with a return and the person's.
TEST(RangeCommandTest, RangeScansWritesTheEvaluationsScansWithPersonLabels) {
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("silhouette_scans_" + std::to_string(getpid()));
  const std::string common = "range-scans --data " + std::string(SILHOUETTE_SHARED_DATA) +
                             " --split dev --stream test --protocol wild --count 2 --threads 2";
  const BinaryRun run = RunEval(common + " --out " + (tmp / "a").string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream lines(run.out);
  std::vector<std::string> printed;
  for (std::string line; std::getline(lines, line);) printed.push_back(line);
  EXPECT_TRUE(FiguresMatch(
      printed,
      {"scan\tperson_model\theight_m\tcarrying\tcontact\tceiling\tfloor_tilt_deg\toccluded",
       "dev-test-wild-1000000\tperson/KatorLegaz__female-01-casual-clothing/"
       "female-01-casual-clothing.obj\t1.70\t0\t1\t1\t1.04\t0.000",
       "dev-test-wild-1000001\tperson/Scopia__mannequinMale/mannequinMale.obj\t1.88\t0\t0\t1\t"
       "4.09\t0.000"}));
  const std::vector<std::string> names = {"dev-test-wild-1000000", "dev-test-wild-1000001"};
  const std::vector<int> known_valid = {175051, 175112}, known_person = {3957, 590};
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    Result<Scan> scan = ReadScanFile((tmp / "a" / (name + ".pcd")).string());
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    EXPECT_EQ(scan->width, 361);
    EXPECT_EQ(scan->height, 500);
    EXPECT_EQ(scan->CountValid(), known_valid[k]) << name;  // wild: dropouts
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
    EXPECT_EQ(person, known_person[k]) << name;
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
