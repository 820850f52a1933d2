// The segmentation cascade on real and held-out scans without a usable pose: a stereo
// camera's table scene (PCL's table_scene_mug_stereo_textured) and the wild scans of
// heldout_dev (tilted floors, VIEWPOINT identity). Each test skips when its data is
// missing from SILHOUETTE_SHARED_DATA and fails when the data is there but unreadable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/detect/segmenter.h"
#include "silhouette/floor/floor_metrics.h"
#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;

const std::string kMugScene =
    std::string(SILHOUETTE_SHARED_DATA) + "/pcl_real_scans/table_scene_mug_stereo_textured.pcd";

// Found once by inspection of the file, in its REP-103 frame (ConvertOpticalToRep103;
// metres), independent of the code under test: the table top is the plane n . p + d = 0
// below (its least-squares fit to the points 0.5 m under the camera, tilted 33 deg from
// the camera's z axis; the file's VIEWPOINT is a 180 deg turn about x, no gravity), and
// the mug is what lies in the box (0.69..0.81 forward, -0.16..0.01 left, -0.20..0.01 up)
// more than 1.5 cm above that plane.
const Eigen::Vector3d kTableNormal(-0.5441, -0.0158, 0.8389);
constexpr double kTableOffsetM = 0.527;
const Eigen::Vector3d kMugBoxMin(0.69, -0.16, -0.20), kMugBoxMax(0.81, 0.01, 0.01);
constexpr double kMugAboveTableM = 0.015;

double AboveTable(const Eigen::Vector3f& p) {
  return kTableNormal.normalized().dot(p.cast<double>()) + kTableOffsetM;
}

bool OnMug(const Eigen::Vector3f& p) {
  const Eigen::Vector3d q = p.cast<double>();
  return (q.array() >= kMugBoxMin.array()).all() && (q.array() <= kMugBoxMax.array()).all() &&
         AboveTable(p) > kMugAboveTableM;
}

TEST(SegmenterRealScanTest, MugOnTableIsAContourOfItsOwnAndTheTableTopIsSupport) {
  if (!fs::exists(kMugScene)) GTEST_SKIP() << kMugScene << " missing";
  Result<Scan> read = ReadScanFile(kMugScene);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  const Scan scan = ConvertOpticalToRep103(std::move(read).value());
  ASSERT_EQ(scan.width, 640);
  ASSERT_EQ(scan.height, 480);

  // With and without the depth split: the mug stands apart from the table either way.
  for (const bool split : {false, true}) {
    SCOPED_TRACE(split ? "depth split on" : "depth split off");
    Segmenter::Params params;
    params.split.enabled = split;
    const Segmenter segmenter(params);
    Result<LabelGrid> labels = segmenter.Label(scan);
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    Result<ViewSegmentation> view =
        segmenter.SegmentView(scan, *labels, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(view.ok()) << view.status().ToString();

    // The table top is support: labelled floor, so not drawn.
    int table = 0, table_floor = 0, mug = 0;
    for (int i = 0; i < scan.size(); ++i) {
      if (!scan.IsValid(i)) continue;
      const Eigen::Vector3f& p = scan.points[static_cast<size_t>(i)];
      mug += OnMug(p);
      if (std::fabs(AboveTable(p)) > 0.01) continue;
      ++table;
      table_floor += (*labels)[static_cast<size_t>(i)] == PointLabel::kFloor;
    }
    ASSERT_GT(table, 50000);
    ASSERT_GT(mug, 2000);
    const double support_share = static_cast<double>(table_floor) / table;

    // The mug's pixels in the range image, and the contour that covers most of them.
    const RangeImage& image = view->image;
    int mug_pixels = 0;
    for (int r = 0; r < image.point_index.rows; ++r) {
      for (int c = 0; c < image.point_index.cols; ++c) {
        const int i = image.point_index(r, c);
        mug_pixels += i >= 0 && OnMug(scan.points[static_cast<size_t>(i)]);
      }
    }
    ASSERT_GT(mug_pixels, 1000);
    int best = -1, best_on_mug = 0, best_pixels = 0;
    for (size_t k = 0; k < view->contours.size(); ++k) {
      const cv::Mat1b mask = ContourMask(view->contours[k], image.gray.size());
      int on_mug = 0, pixels = 0;
      for (int r = 0; r < mask.rows; ++r) {
        for (int c = 0; c < mask.cols; ++c) {
          const int i = image.point_index(r, c);
          if (!mask(r, c) || i < 0) continue;
          ++pixels;
          on_mug += OnMug(scan.points[static_cast<size_t>(i)]);
        }
      }
      if (on_mug > best_on_mug)
        best = static_cast<int>(k), best_on_mug = on_mug, best_pixels = pixels;
    }
    std::printf(
        "depth split %s: table top: %d points, %.4f labelled floor; mug: %d points, %d pixels; "
        "range image %d x %d "
        "(%.2f px/deg), %zu contours; the mug's contour: %d of its %d pixels on the mug\n",
        split ? "on" : "off", table, support_share, mug, mug_pixels, image.gray.cols,
        image.gray.rows, std::numbers::pi / 180.0 / image.projection.rad_per_px,
        view->contours.size(), best_on_mug, best_pixels);
    EXPECT_GT(support_share, 0.9) << "the table top is not support";
    ASSERT_GE(best, 0) << "no contour holds the mug";
    EXPECT_GT(best_on_mug, 0.8 * mug_pixels) << "the mug is split";
    EXPECT_GT(best_on_mug, 0.8 * best_pixels) << "the mug's contour holds other things";
  }
}

// heldout_dev/range/wild: the 17 scans (positives and negatives) with per-point labels.
struct WildScan {
  std::string name;
  Scan scan;
  std::vector<uint32_t> truth;   // per cell of `scan` (rows flipped as the reader did)
  Eigen::Vector3d floor_normal;  // from the scan's JSON, scanner frame
};

// The floor normal of the JSON's "plane_in_scanner_frame" (the file format is fixed;
// reading three numbers needs no JSON library).
bool ReadFloorNormal(const std::string& path, Eigen::Vector3d* normal) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  size_t at = s.find("\"plane_in_scanner_frame\"");
  if (at == std::string::npos || (at = s.find('[', at)) == std::string::npos) return false;
  double x, y, z;
  if (std::sscanf(s.c_str() + at, "[%lf, %lf, %lf]", &x, &y, &z) != 3) return false;
  *normal = Eigen::Vector3d(x, y, z).normalized();
  return true;
}

std::vector<WildScan> ReadWildScans(std::string* skip) {
  const fs::path dir = fs::path(SILHOUETTE_SHARED_DATA) / "heldout_dev/range/wild";
  std::vector<WildScan> out;
  if (!fs::is_directory(dir)) {
    *skip = dir.string() + " missing";
    return out;
  }
  std::vector<fs::path> files;
  for (const auto& sub : {"positives", "negatives"}) {
    for (const auto& e : fs::directory_iterator(dir / sub)) {
      if (e.path().extension() == ".pcd") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& pcd : files) {
    WildScan w;
    w.name = pcd.filename().string();
    Result<Scan> scan = ReadScanFile(pcd.string());
    EXPECT_TRUE(scan.ok()) << pcd << ": " << scan.status().ToString();
    if (!scan.ok()) continue;
    w.scan = std::move(scan).value();
    // The file's rows run from +60 deg down (INDEX.md); the reader put the lowest first.
    std::ifstream in(fs::path(pcd).replace_extension(".labels"));
    std::vector<uint32_t> file;
    for (uint32_t v; in >> v;) file.push_back(v);
    EXPECT_EQ(file.size(), static_cast<size_t>(w.scan.size())) << pcd;
    EXPECT_TRUE(ReadFloorNormal(fs::path(pcd).replace_extension(".json").string(), &w.floor_normal))
        << pcd;
    if (file.size() != static_cast<size_t>(w.scan.size())) continue;
    const int width = w.scan.width, height = w.scan.height;
    w.truth.resize(file.size());
    for (int r = 0; r < height; ++r) {
      for (int c = 0; c < width; ++c) {
        w.truth[static_cast<size_t>(r) * width + c] =
            file[static_cast<size_t>(height - 1 - r) * width + c];
      }
    }
    out.push_back(std::move(w));
  }
  if (out.empty()) ADD_FAILURE() << dir << ": no scan read";
  return out;
}

TEST(SegmenterRealScanTest, WildHeldoutScansWithoutPoseGetTheirFloorFromTheSupportPlane) {
  std::string skip;
  const std::vector<WildScan> scans = ReadWildScans(&skip);
  if (!skip.empty()) GTEST_SKIP() << skip;
  ASSERT_EQ(scans.size(), 17u);
  FloorProtocol protocol;  // 1 = floor; 0 (no return) is never labelled floor
  protocol.ground_classes = {1};
  protocol.ignored_classes = {0};
  protocol.class_mask = 0xFFFFFFFFu;
  Segmenter::Params without;
  without.level_by_support_plane = false;
  const Segmenter with_support({}), paper(without);
  FloorScore total_with, total_without;
  double worst_normal_deg = 0;
  for (const WildScan& w : scans) {
    ASSERT_TRUE(HasNoPose(w.scan)) << w.name;
    Result<SupportPlane> plane = SupportPlaneFinder({}).Find(w.scan);
    ASSERT_TRUE(plane.ok()) << w.name << ": " << plane.status().ToString();
    worst_normal_deg =
        std::max(worst_normal_deg, std::acos(std::min(1.0, plane->normal.dot(w.floor_normal))) *
                                       180.0 / std::numbers::pi);
    for (auto [segmenter, total] :
         {std::pair{&with_support, &total_with}, {&paper, &total_without}}) {
      Result<LabelGrid> labels = segmenter->Label(w.scan);
      ASSERT_TRUE(labels.ok()) << w.name << ": " << labels.status().ToString();
      Result<FloorScore> score = ScoreFloor(*labels, w.truth, protocol);
      ASSERT_TRUE(score.ok()) << score.status().ToString();
      total->true_positives += score->true_positives;
      total->false_positives += score->false_positives;
      total->false_negatives += score->false_negatives;
    }
  }
  std::printf(
      "wild heldout_dev, %zu scans, floor labels: without support plane P %.4f R %.4f F1 %.4f; "
      "with P %.4f R %.4f F1 %.4f; support normal within %.3f deg of the true floor's\n",
      scans.size(), total_without.precision(), total_without.recall(), total_without.f1(),
      total_with.precision(), total_with.recall(), total_with.f1(), worst_normal_deg);
  EXPECT_LT(worst_normal_deg, 0.2);
  EXPECT_GT(total_with.f1(), total_without.f1() + 0.02);
  EXPECT_GT(total_with.recall(), total_without.recall() - 0.005);
}

// The wall labels against the scans' own (3 = wall, 100 + i = object instance i): what
// becomes wall is wall, and almost nothing of a person or of the furniture does. Half of
// the walls' points are found (0.53 measured): most of the rest are the walls beside the
// scanner, where the tilting scanner's rows converge and a tile of 8 x 8 cells is nearly
// a line, which fits no plane.
TEST(SegmenterRealScanTest, WildHeldoutWallLabelsAreTheRoomsWalls) {
  std::string skip;
  const std::vector<WildScan> scans = ReadWildScans(&skip);
  if (!skip.empty()) GTEST_SKIP() << skip;
  ASSERT_EQ(scans.size(), 17u);
  const Segmenter segmenter({});
  long true_walls = 0, found_walls = 0, right_walls = 0, object_points = 0, object_as_wall = 0;
  for (const WildScan& w : scans) {
    Result<LabelGrid> labels = segmenter.Label(w.scan);
    ASSERT_TRUE(labels.ok()) << w.name << ": " << labels.status().ToString();
    for (int i = 0; i < w.scan.size(); ++i) {
      const bool wall = (*labels)[i] == PointLabel::kWall;
      true_walls += w.truth[i] == 3;
      found_walls += wall;
      right_walls += wall && w.truth[i] == 3;
      object_points += w.truth[i] >= 100;
      object_as_wall += wall && w.truth[i] >= 100;
    }
  }
  const double precision = static_cast<double>(right_walls) / std::max(1L, found_walls);
  const double recall = static_cast<double>(right_walls) / std::max(1L, true_walls);
  const double objects_lost = static_cast<double>(object_as_wall) / std::max(1L, object_points);
  std::printf(
      "wild heldout_dev, %zu scans, wall labels: precision %.4f, recall %.4f; %.4f of the "
      "object points (%ld of %ld) labelled wall\n",
      scans.size(), precision, recall, objects_lost, object_as_wall, object_points);
  EXPECT_GT(precision, 0.97);
  EXPECT_GT(recall, 0.5);
  EXPECT_LT(objects_lost, 0.02);
}

}  // namespace
}  // namespace silhouette
