#include "silhouette/range_image/range_image_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureBox;
using testing::FixtureGrid;
using testing::FixturePlane;
using testing::FixtureScan;
using testing::FixtureScene;
using testing::MakeFixtureScan;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kWall = 0, kFloor = 1, kBox = 2;  // surfaces of WallFloorBoxScene

// view_from_scanner of a camera at `position` (scanner frame) looking the same way.
Eigen::Isometry3d CameraAt(const Eigen::Vector3d& position) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = -position;
  return t;
}

RangeImage RenderOk(const FixtureScan& f, const RangeImageRenderer::Params& params = {},
                    const Eigen::Isometry3d& view = Eigen::Isometry3d::Identity(),
                    bool with_labels = true) {
  Result<RangeImage> image =
      RangeImageRenderer(params).Render(f.scan, with_labels ? f.labels : LabelGrid{}, view);
  EXPECT_TRUE(image.ok()) << image.status().ToString();
  return image.ok() ? *image : RangeImage{};
}

int SurfaceAt(const FixtureScan& f, const RangeImage& image, int r, int c) {
  const int i = image.point_index(r, c);
  return i < 0 ? -1 : f.surface[i];
}

int CountSurface(const FixtureScan& f, const RangeImage& image, int surface) {
  int n = 0;
  for (int r = 0; r < image.point_index.rows; ++r)
    for (int c = 0; c < image.point_index.cols; ++c) n += SurfaceAt(f, image, r, c) == surface;
  return n;
}

double PixelAzimuth(const RangeImage& image, double col) {
  return image.projection.azimuth_max_rad - (col + 0.5) * image.projection.rad_per_px;
}
double PixelElevation(const RangeImage& image, double row) {
  return image.projection.elevation_max_rad - (row + 0.5) * image.projection.rad_per_px;
}

// A wall 6 m ahead, and a grid of the 3DLS's 361 x 500 spacing (0.5 deg x 0.24 deg)
// over 30 x 30 deg of it.
FixtureScene WallAhead() {
  FixtureScene wall;
  wall.planes.push_back({Eigen::Vector3d::UnitX(), 6.0, PointLabel::kObject});
  return wall;
}
FixtureGrid ThreeDlsGrid() {
  FixtureGrid fine;
  fine.width = 61;
  fine.height = 126;
  fine.azimuth_first_deg = -15;
  fine.azimuth_last_deg = 15;
  fine.elevation_first_deg = -15;
  fine.elevation_last_deg = 15;
  return fine;
}

// Wall pixels among the 8-neighbours of box pixels, counted once per box pixel.
int WallPixelsTouchingTheBox(const FixtureScan& f, const RangeImage& image) {
  int n = 0;
  for (int r = 1; r + 1 < image.gray.rows; ++r) {
    for (int c = 1; c + 1 < image.gray.cols; ++c) {
      if (SurfaceAt(f, image, r, c) != kBox) continue;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) n += SurfaceAt(f, image, r + dr, c + dc) == kWall;
    }
  }
  return n;
}

// Zero pixels not connected to the image border (holes in the rendered surfaces).
int CountHoles(const cv::Mat1b& gray) {
  cv::Mat1b empty = gray == 0;
  cv::Mat1b padded;
  cv::copyMakeBorder(empty, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 255);
  cv::floodFill(padded, cv::Point(0, 0), 0, nullptr, 0, 0, 4);
  return cv::countNonZero(padded);
}

TEST(RangeImageRendererTest, ObjectBeforeWallIsEnclosedByEmptyPixels) {
  FixtureGrid fine_rows;  // rows 0.24 deg apart: closer than the 0.25 deg pixels
  fine_rows.height = 167;
  for (const FixtureGrid& grid : {FixtureGrid{}, fine_rows}) {
    const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene(), grid);
    // From the scanner the mesh leaves a gap at the jump; from the displaced cameras the
    // box overlaps the wall on one side, and the border must still be there.
    for (const Eigen::Isometry3d& view :
         {Eigen::Isometry3d::Identity(), CameraAt({0, 0.5, 0.2}), CameraAt({0, -0.5, -0.2})}) {
      const RangeImage image = RenderOk(f, {}, view);
      ASSERT_GT(CountSurface(f, image, kBox), 1000);
      ASSERT_GT(CountSurface(f, image, kWall), 1000);
      // findContours links 8-neighbours: not one wall pixel may touch the box.
      EXPECT_EQ(WallPixelsTouchingTheBox(f, image), 0)
          << "rows " << grid.height << ", view " << view.translation().transpose();
    }
  }
}

TEST(RangeImageRendererTest, NoTriangleBridgesAJump) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  // Box points are at most 3.6 m away, wall points at least 6 m: nothing in between
  // unless a triangle spans the jump.
  const auto count_between = [](const RangeImage& image) {
    cv::Mat1b between = (image.range_m > 3.7f) & (image.range_m < 5.95f);
    return cv::countNonZero(between);
  };
  EXPECT_EQ(count_between(RenderOk(f)), 0);
  RangeImageRenderer::Params bridging;
  bridging.max_jump_m = 10.0;
  EXPECT_GT(count_between(RenderOk(f, bridging)), 50);  // the check can see bridges
}

TEST(RangeImageRendererTest, ContinuousSurfaceIsFilledWithoutHolesAndTrueRanges) {
  const FixtureScene wall = WallAhead();
  for (const FixtureGrid& grid : {FixtureGrid{}, ThreeDlsGrid()}) {
    const FixtureScan f = MakeFixtureScan(wall, grid);
    for (const Eigen::Isometry3d& view :
         {Eigen::Isometry3d::Identity(), CameraAt({0.3, 0.5, 0.2})}) {
      const RangeImage image = RenderOk(f, {}, view);
      EXPECT_EQ(CountHoles(image.gray), 0);
      // The rectangle the grid covers is drawn completely (identity: a regular lattice).
      if (view.matrix() == Eigen::Matrix4d::Identity()) {
        const Eigen::Vector2d top_left = image.projection.Project(
            testing::Direction(grid.azimuth_last_deg * kDeg, grid.elevation_last_deg * kDeg));
        const Eigen::Vector2d bottom_right = image.projection.Project(
            testing::Direction(grid.azimuth_first_deg * kDeg, grid.elevation_first_deg * kDeg));
        const cv::Rect inside(
            cv::Point(std::ceil(top_left.x()), std::ceil(top_left.y())),
            cv::Point(std::floor(bottom_right.x()), std::floor(bottom_right.y())));
        ASSERT_GT(inside.area(), 100 * 100);
        EXPECT_EQ(cv::countNonZero(image.gray(inside)), inside.area());
      }
      // Interpolated ranges follow the plane seen from the view.
      const Eigen::Vector3d origin = view.inverse().translation();
      double worst = 0;
      for (int r = 0; r < image.gray.rows; ++r) {
        for (int c = 0; c < image.gray.cols; ++c) {
          if (image.gray(r, c) == 0) continue;
          const Eigen::Vector3d dir =
              testing::Direction(PixelAzimuth(image, c), PixelElevation(image, r));
          const auto hit = testing::CastRay(wall, origin, dir);
          ASSERT_TRUE(hit.has_value());
          worst = std::max(worst, std::fabs(hit->first - image.range_m(r, c)));
        }
      }
      EXPECT_LT(worst, 0.02);
    }
  }
}

// Returns lost inside one surface leave no hole, singly or two in a row; a run longer
// than max_dropout_cells does, and so does every one with the fill off.
TEST(RangeImageRendererTest, DropoutsInsideASurfaceLeaveNoHole) {
  FixtureScan f = MakeFixtureScan(WallAhead(), ThreeDlsGrid());
  const auto drop = [&](int row, int col) {
    const int i = row * f.scan.width + col;
    f.scan.valid[i] = 0;
    f.scan.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    f.labels[i] = PointLabel::kInvalid;
  };
  drop(30, 20);                  // alone
  drop(60, 30), drop(60, 31);    // two in a row
  drop(90, 40), drop(91, 40);    // two in a column
  drop(100, 10), drop(101, 11);  // two diagonally
  RangeImageRenderer::Params off;
  off.max_dropout_cells = 0;
  EXPECT_GT(CountHoles(RenderOk(f, off).gray), 8);
  EXPECT_EQ(CountHoles(RenderOk(f).gray), 0);
  for (const Eigen::Isometry3d& view : {CameraAt({0.3, 0.5, 0.2})}) {
    EXPECT_EQ(CountHoles(RenderOk(f, {}, view).gray), 0);
  }
  // Three in a row are more than the default two: a hole stays.
  drop(20, 45), drop(20, 46), drop(20, 47);
  drop(19, 46), drop(21, 46);  // and its column neighbours, so no column run bridges it
  EXPECT_GT(CountHoles(RenderOk(f).gray), 0);
}

// A lost return at the edge of an object before a wall fills from the object's side
// only: the border between them stays.
TEST(RangeImageRendererTest, DropoutAtADepthStepKeepsTheBorder) {
  FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  // Lose every box point that has a wall neighbour in its row, and the wall points
  // next to the box: the worst case for a bridge across the step.
  const int w = f.scan.width, h = f.scan.height;
  std::vector<int> lost;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c + 1 < w; ++c) {
      const int a = r * w + c, b = a + 1;
      if ((f.surface[a] == kBox) != (f.surface[b] == kBox) && f.surface[a] >= 0 &&
          f.surface[b] >= 0) {
        lost.push_back(f.surface[a] == kBox ? a : b);
      }
    }
  }
  ASSERT_GT(lost.size(), 20u);
  for (const int i : lost) {
    f.scan.valid[i] = 0;
    f.scan.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    f.labels[i] = PointLabel::kInvalid;
  }
  const RangeImage image = RenderOk(f);
  EXPECT_EQ(WallPixelsTouchingTheBox(f, image), 0);
  const cv::Mat1b between = (image.range_m > 3.7f) & (image.range_m < 5.95f);
  EXPECT_EQ(cv::countNonZero(between), 0);
}

// A box 3-3.4 m ahead of the wall at 6 m whose outermost column on the right is flying:
// its returns landed between box and wall (4.6 / 5.2 m, alternating, as mixed pixels'
// shares vary), joined to neither. Snapped, they are drawn at the box's range and the box
// is as wide as without them; unsnapped they fall out of the mesh. The same column at one
// range along its length is a thin object (a pole) and is drawn where it is.
TEST(RangeImageRendererTest, FlyingPixelsAtAnEdgeAreDrawnOnTheNearerSurface) {
  const FixtureScan clean = MakeFixtureScan(testing::WallFloorBoxScene());
  const int w = clean.scan.width, h = clean.scan.height;
  std::vector<int> edge;  // per row, the box's rightmost cell (the wall beyond it)
  for (int r = 0; r < h; ++r) {
    for (int c = 1; c + 1 < w; ++c) {
      const int i = r * w + c;
      if (clean.surface[i] == kBox && clean.surface[i + 1] == kWall &&
          clean.surface[i - 1] == kBox) {
        edge.push_back(i);
      }
    }
  }
  ASSERT_GT(edge.size(), 20u);
  const auto with_edge_at = [&](auto range_of) {
    FixtureScan f = clean;
    for (size_t k = 0; k < edge.size(); ++k) {
      Eigen::Vector3f& p = f.scan.points[edge[k]];
      p *= range_of(k) / p.norm();
    }
    return f;
  };
  const FixtureScan flying = with_edge_at([](size_t k) { return k % 2 ? 4.6f : 5.2f; });
  const FixtureScan pole = with_edge_at([](size_t) { return 4.9f; });
  const auto box_pixels = [](const RangeImage& image) {
    return cv::countNonZero(image.range_m < 3.6f);
  };
  const auto between_pixels = [](const RangeImage& image) {
    return cv::countNonZero((image.range_m > 3.7f) & (image.range_m < 5.95f));
  };
  RangeImageRenderer::Params off;
  off.snap_flying_pixels = false;
  const int clean_box = box_pixels(RenderOk(clean));
  const RangeImage snapped = RenderOk(flying);
  EXPECT_GE(box_pixels(snapped), clean_box - static_cast<int>(edge.size()) / 4);
  EXPECT_EQ(between_pixels(snapped), 0);
  EXPECT_LT(box_pixels(RenderOk(flying, off)), clean_box - static_cast<int>(edge.size()) / 2);
  // The pole: drawn at its range, its ends aside (a cell at an end continues one way).
  const RangeImage pole_image = RenderOk(pole);
  EXPECT_GT(between_pixels(pole_image), static_cast<int>(edge.size()) * 3 / 4);
  EXPECT_NEAR(box_pixels(pole_image), box_pixels(RenderOk(pole, off)), 4);
  // A virtual view moves the snapped vertices with the rest of the box.
  const Eigen::Isometry3d view = CameraAt({0.0, 0.5, 0.2});
  EXPECT_GE(box_pixels(RenderOk(flying, {}, view)),
            box_pixels(RenderOk(clean, {}, view)) - static_cast<int>(edge.size()) / 4);
}

TEST(RangeImageRendererTest, EachPixelMapsToAPointProjectingNearIt) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  for (const Eigen::Isometry3d& view : {Eigen::Isometry3d::Identity(), CameraAt({0, 0.5, 0.2})}) {
    const RangeImage image = RenderOk(f, {}, view);
    double worst = 0;
    int mapped = 0;
    for (int r = 0; r < image.point_index.rows; ++r) {
      for (int c = 0; c < image.point_index.cols; ++c) {
        const int i = image.point_index(r, c);
        EXPECT_EQ(i < 0, image.gray(r, c) == 0);
        if (i < 0) continue;
        ++mapped;
        const Eigen::Vector2d px = image.projection.Project(view * f.scan.points[i].cast<double>());
        worst = std::max(worst, (px - Eigen::Vector2d(c + 0.5, r + 0.5)).norm());
      }
    }
    EXPECT_GT(mapped, 10000);
    // Grid cells are 2 x 2 px: the heaviest vertex is at most ~1.5 px away.
    EXPECT_LE(worst, 2.0);
  }
}

TEST(RangeImageRendererTest, FloorAndCeilingAreRemovedWhenLabelled) {
  FixtureScene scene = testing::WallFloorBoxScene();
  scene.planes.push_back({Eigen::Vector3d::UnitZ(), 1.5, PointLabel::kCeiling});
  FixtureGrid grid;
  grid.elevation_first_deg = -30;
  grid.elevation_last_deg = 30;
  const FixtureScan f = MakeFixtureScan(scene, grid);
  constexpr int kCeiling = 2, kBoxHere = 3;
  const RangeImage removed = RenderOk(f);
  EXPECT_EQ(CountSurface(f, removed, kFloor), 0);
  EXPECT_EQ(CountSurface(f, removed, kCeiling), 0);
  EXPECT_GT(CountSurface(f, removed, kBoxHere), 1000);
  // Without labels, or with removal off, they are drawn: the check above can fail.
  const RangeImage unlabelled = RenderOk(f, {}, Eigen::Isometry3d::Identity(), false);
  EXPECT_GT(CountSurface(f, unlabelled, kFloor), 1000);
  EXPECT_GT(CountSurface(f, unlabelled, kCeiling), 1000);
  RangeImageRenderer::Params keep;
  keep.remove_floor = false;
  const RangeImage kept = RenderOk(f, keep);
  EXPECT_GT(CountSurface(f, kept, kFloor), 1000);
  EXPECT_EQ(CountSurface(f, kept, kCeiling), 0);
}

TEST(RangeImageRendererTest, NearIsBrightAndGrayIsLinearInRange) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  RangeImageRenderer::Params params;
  params.min_range_m = 1.0;
  params.max_range_m = 11.0;
  const RangeImage image = RenderOk(f, params);
  int checked = 0;
  for (int r = 0; r < image.gray.rows; ++r) {
    for (int c = 0; c < image.gray.cols; ++c) {
      const float range = image.range_m(r, c);
      if (range == 0) {
        EXPECT_EQ(image.gray(r, c), 0);
        continue;
      }
      const double expected = 255.0 - 254.0 * (range - 1.0) / 10.0;
      EXPECT_NEAR(image.gray(r, c), expected, 0.51);
      ++checked;
      if (SurfaceAt(f, image, r, c) == kBox) {
        EXPECT_GT(image.gray(r, c), 190);
      }
      if (SurfaceAt(f, image, r, c) == kWall) {
        EXPECT_LT(image.gray(r, c), 130);
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

// Azimuth/elevation extent (radians) of the pixels showing `surface`.
struct Extent {
  double az_min = 1e9, az_max = -1e9, el_min = 1e9, el_max = -1e9;
};
Extent SurfaceExtent(const FixtureScan& f, const RangeImage& image, int surface) {
  Extent e;
  for (int r = 0; r < image.gray.rows; ++r) {
    for (int c = 0; c < image.gray.cols; ++c) {
      if (SurfaceAt(f, image, r, c) != surface) continue;
      e.az_min = std::min(e.az_min, PixelAzimuth(image, c));
      e.az_max = std::max(e.az_max, PixelAzimuth(image, c));
      e.el_min = std::min(e.el_min, PixelElevation(image, r));
      e.el_max = std::max(e.el_max, PixelElevation(image, r));
    }
  }
  return e;
}

TEST(RangeImageRendererTest, VirtualViewMovesTheObjectAsGeometryPredicts) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  // The grid samples every 0.5 deg, so a silhouette ends up to one sample inside.
  const double tol = 0.6 * kDeg;
  // Camera 0.5 m to the left: the box (x 3..3.4, y -0.4..0.4) moves right; its right
  // edge is the front-right corner, its left edge the back-left corner.
  const RangeImage left = RenderOk(f, {}, CameraAt({0, 0.5, 0}));
  const Extent e = SurfaceExtent(f, left, kBox);
  EXPECT_NEAR(e.az_min, std::atan2(-0.9, 3.0), tol);
  EXPECT_NEAR(e.az_max, std::atan2(-0.1, 3.4), tol);
  // From the scanner itself it is centred.
  const Extent e0 = SurfaceExtent(f, RenderOk(f), kBox);
  EXPECT_NEAR(e0.az_min, std::atan2(-0.4, 3.0), tol);
  EXPECT_NEAR(e0.az_max, std::atan2(0.4, 3.0), tol);
  // Camera 0.2 m lower: the top edge (z = 0.2, nearest at x = 3) rises.
  const Extent low = SurfaceExtent(f, RenderOk(f, {}, CameraAt({0, 0, -0.2})), kBox);
  EXPECT_NEAR(low.el_max, std::atan2(0.4, 3.0), tol);
  EXPECT_NEAR(e0.el_max, std::atan2(0.2, 3.0), tol);
}

// A room 12 m x 12 m with a box straight behind the scanner, scanned over a full turn.
FixtureScene RoomWithBoxBehind() {
  FixtureScene s;
  const std::vector<Eigen::Vector3d> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  for (const Eigen::Vector3d& n : normals) s.planes.push_back({n, 6.0, PointLabel::kObject});
  s.planes.push_back({-Eigen::Vector3d::UnitZ(), 1.0, PointLabel::kFloor});
  s.boxes.push_back({Eigen::Vector3d(-3.4, -0.5, -1.0), Eigen::Vector3d(-3.0, 0.5, 0.5)});
  return s;
}
constexpr int kRoomBox = 5;

TEST(RangeImageRendererTest, FullTurnSplitsTrianglesAtTheSeamInsteadOfSmearing) {
  FixtureGrid grid;
  grid.height = 41;
  grid.elevation_first_deg = -10;
  grid.elevation_last_deg = 10;
  grid.width = 720;
  // Columns start ahead and turn left: the scan crosses +-180 deg between two columns.
  grid.azimuth_first_deg = 0.5;
  grid.azimuth_last_deg = 360;
  const FixtureScan f = MakeFixtureScan(RoomWithBoxBehind(), grid);
  const RangeImage image = RenderOk(f);
  ASSERT_EQ(image.projection.width, 1440);
  const Extent e = SurfaceExtent(f, image, kRoomBox);
  // The box straddles the seam: it appears at both ends of the image.
  int box_left = 0, box_right = 0, near_in_middle = 0;
  for (int r = 0; r < image.gray.rows; ++r) {
    for (int c = 0; c < image.gray.cols; ++c) {
      if (SurfaceAt(f, image, r, c) == kRoomBox) (c < 720 ? box_left : box_right)++;
      // A smeared seam triangle would paint the box's 3 m across the image; ahead the
      // nearest wall is 6 m away.
      if (c > 100 && c < 1340 && image.range_m(r, c) > 0)
        near_in_middle += image.range_m(r, c) < 5.9f;
    }
  }
  EXPECT_GT(box_left, 500);
  EXPECT_GT(box_right, 500);
  EXPECT_EQ(near_in_middle, 0);
  EXPECT_GT(e.el_max, 0.0);
  // The same scene with the scan's own seam behind: the box covers as many pixels, give
  // or take the one column pair that the grid does not connect there.
  grid.azimuth_first_deg = -179.5;
  grid.azimuth_last_deg = 180;
  const FixtureScan g = MakeFixtureScan(RoomWithBoxBehind(), grid);
  const int reference = CountSurface(g, RenderOk(g), kRoomBox);
  EXPECT_NEAR(box_left + box_right, reference, 0.05 * reference);
}

TEST(RangeImageRendererTest, HalfTurnLookingBackFitsItsExtent) {
  FixtureGrid grid;
  grid.height = 41;
  grid.elevation_first_deg = -10;
  grid.elevation_last_deg = 10;
  grid.width = 361;
  grid.azimuth_first_deg = 90;
  grid.azimuth_last_deg = 270;
  const FixtureScan f = MakeFixtureScan(RoomWithBoxBehind(), grid);
  const RangeImage image = RenderOk(f);
  EXPECT_NEAR(image.projection.width, 180 * 4, 8);
  const Extent e = SurfaceExtent(f, image, kRoomBox);
  // The box straight behind is in the middle of the image, in one piece as wide as its
  // points (give or take a pixel at either side).
  const auto wrap = [](double a) { return std::remainder(a, 2 * std::numbers::pi); };
  const double mid_az =
      image.projection.azimuth_max_rad - 0.5 * image.projection.width * image.projection.rad_per_px;
  EXPECT_NEAR(wrap(mid_az - std::numbers::pi), 0.0, 0.5 * kDeg);
  double point_min = 1e9, point_max = -1e9;  // relative to straight behind
  for (int i = 0; i < f.scan.size(); ++i) {
    if (f.surface[i] != kRoomBox) continue;
    const double a =
        wrap(std::atan2(f.scan.points[i].y(), f.scan.points[i].x()) - std::numbers::pi);
    point_min = std::min(point_min, a);
    point_max = std::max(point_max, a);
  }
  EXPECT_NEAR(wrap(e.az_min - std::numbers::pi), point_min, 0.5 * kDeg);
  EXPECT_NEAR(wrap(e.az_max - std::numbers::pi), point_max, 0.5 * kDeg);
}

TEST(RangeImageRendererTest, HorizontalCapKeepsTheForwardPart) {
  FixtureGrid grid;
  grid.height = 21;
  grid.elevation_first_deg = -5;
  grid.elevation_last_deg = 5;
  grid.width = 720;
  grid.azimuth_first_deg = -179.5;
  grid.azimuth_last_deg = 180;
  const FixtureScan f = MakeFixtureScan(RoomWithBoxBehind(), grid);
  RangeImageRenderer::Params params;
  params.max_fov_horizontal_deg = 90;
  const RangeImage image = RenderOk(f, params);
  EXPECT_NEAR(image.projection.width, 90 * 4, 6);
  EXPECT_NEAR(PixelAzimuth(image, 0.5 * image.projection.width - 0.5), 0.0, 0.3 * kDeg);
  EXPECT_EQ(CountSurface(f, image, kRoomBox), 0);  // it is behind
  params.max_width_px = 200;
  EXPECT_EQ(RenderOk(f, params).projection.width, 200);
}

TEST(RangeImageRendererTest, RelativeJumpKeepsAGrazingFloorConnected) {
  FixtureScene floor;
  floor.planes.push_back({-Eigen::Vector3d::UnitZ(), 1.0, PointLabel::kObject});
  FixtureGrid grid;
  grid.elevation_first_deg = -20;
  grid.elevation_last_deg = -3.5;  // 16.6 m away; rows 0.5 deg apart are metres apart
  grid.height = 34;
  const FixtureScan f = MakeFixtureScan(floor, grid);
  RangeImageRenderer::Params fixed;
  RangeImageRenderer::Params relative;
  relative.max_jump_fraction = 0.2;
  const int n_fixed = cv::countNonZero(RenderOk(f, fixed).gray);
  const int n_relative = cv::countNonZero(RenderOk(f, relative).gray);
  EXPECT_GT(n_relative, n_fixed + n_fixed / 10);
}

TEST(RangeImageRendererTest, IsolatedPointIsOnePixel) {
  Scan scan;
  scan.width = 5;
  scan.height = 5;
  scan.points.assign(25, Eigen::Vector3f::Constant(NAN));
  scan.valid.assign(25, 0);
  scan.points[12] = Eigen::Vector3f(4, 1, 0.5);
  scan.valid[12] = 1;
  Result<RangeImage> image = RangeImageRenderer({}).Render(scan, {});
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_EQ(cv::countNonZero(image->gray), 1);
  const Eigen::Vector2d px = image->projection.Project(scan.points[12].cast<double>());
  EXPECT_EQ(image->point_index(static_cast<int>(px.y()), static_cast<int>(px.x())), 12);
  EXPECT_NEAR(image->range_m(static_cast<int>(px.y()), static_cast<int>(px.x())),
              scan.points[12].norm(), 1e-4);
}

TEST(RangeImageRendererTest, RejectsBadInput) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  const RangeImageRenderer renderer({});
  LabelGrid short_labels(f.labels.begin(), f.labels.end() - 1);
  Result<RangeImage> r = renderer.Render(f.scan, short_labels);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("labels"), std::string::npos);

  r = renderer.Render(Scan{}, {});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);

  Scan broken = f.scan;
  broken.points[100] = Eigen::Vector3f(NAN, 0, 0);
  broken.valid[100] = 1;
  r = renderer.Render(broken, {});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("scan.points[100]"), std::string::npos);

  LabelGrid all_floor(f.labels.size(), PointLabel::kFloor);
  r = renderer.Render(f.scan, all_floor);
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);

  RangeImageRenderer::Params far_only;
  far_only.min_range_m = 50;
  far_only.max_range_m = 60;
  EXPECT_EQ(RangeImageRenderer(far_only).Render(f.scan, f.labels).status().code(),
            StatusCode::kFailedPrecondition);

  Eigen::Isometry3d bad_view = Eigen::Isometry3d::Identity();
  bad_view.translation().x() = NAN;
  EXPECT_EQ(renderer.Render(f.scan, f.labels, bad_view).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(RangeImageRendererTest, ValidateNamesTheField) {
  const auto message = [](auto mutate) {
    RangeImageRenderer::Params p;
    mutate(p);
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  using P = RangeImageRenderer::Params;
  EXPECT_EQ(message([](P& p) { p.pixels_per_degree = 0; }).rfind("pixels_per_degree", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_jump_m = -1; }).rfind("max_jump_m", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_jump_fraction = NAN; }).rfind("max_jump_fraction", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_range_m = 0; }).rfind("max_range_m", 0), 0u);
  EXPECT_EQ(
      message([](P& p) { p.max_fov_horizontal_deg = 400; }).rfind("max_fov_horizontal_deg", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_fov_vertical_deg = 0; }).rfind("max_fov_vertical_deg", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_width_px = 2; }).rfind("max_width_px", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.max_height_px = -5; }).rfind("max_height_px", 0), 0u);
  EXPECT_TRUE(P{}.Validate().ok());
  RangeImageRenderer::Params bad;
  bad.pixels_per_degree = -1;
  const FixtureScan f = MakeFixtureScan(testing::WallFloorBoxScene());
  EXPECT_EQ(RangeImageRenderer(bad).Render(f.scan, f.labels).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
