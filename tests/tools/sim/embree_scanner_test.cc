// The virtual scanner on meshes (SyntheticScanner + EmbreeGeometry as ExternalGeometry):
// ranges against closed-form ray-plane distances, a mesh box against the analytic
// OrientedBox, the nearest-of-both rule, instance ids and the ExternalGeometry contract.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

#include "silhouette/synth/synthetic_scanner.h"
#include "tests/testing/scanner_fixtures.h"
#include "tools/sim/embree_geometry.h"
#include "tools/sim/mesh_scenes.h"
#include "tools/sim/triangle_mesh.h"

namespace silhouette::sim {
namespace {

using testing::ExactScannerParams;
using testing::ExpectedRay;

constexpr double kPi = std::numbers::pi;

// A square of side 2 * half in the plane through `center` spanned by unit u and v.
TriangleMesh Square(const Eigen::Vector3d& center, const Eigen::Vector3d& u,
                    const Eigen::Vector3d& v, double half) {
  TriangleMesh m;
  for (double a : {-1.0, 1.0}) {
    for (double b : {-1.0, 1.0}) m.vertices.push_back(center + half * (a * u + b * v));
  }
  m.triangles = {{0, 1, 3}, {0, 3, 2}};
  return m;
}

std::shared_ptr<const TriangleMesh> Share(TriangleMesh m) {
  return std::make_shared<const TriangleMesh>(std::move(m));
}

Pose At(const Eigen::Vector3d& p) {
  Pose pose;
  pose.position = p;
  return pose;
}

TEST(EmbreeScannerTest, PlaneAheadGivesRangeOverCosines) {
  // A vertical square 4 m ahead (x = 4), 6 m wide and high, centred at the scanner's
  // height; floor at z = 0, scanner at z = 1. A ray (el e, az a) meets x = 4 at
  // t = 4 / (cos e cos a), unless it meets the floor first or passes the square.
  const double d = 4.0, half = 3.0, h = 1.0;
  SyntheticScene base;
  Result<SyntheticScene> scene = WithMeshes(
      base, {{Share(Square({d, 0, h}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), half)),
              Eigen::Affine3d::Identity(), "wall_mesh"}});
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  const SyntheticScanner::Params p = ExactScannerParams();
  Result<SyntheticScan> scan = SyntheticScanner(p).Capture(*scene, At({0, 0, h}), 1);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->instance_class.size(), 2u);
  EXPECT_EQ(scan->instance_class[1], "wall_mesh");
  int on_plane = 0;
  for (int row = 0; row < p.lines; ++row) {
    for (int col = 0; col < p.points_per_line; ++col) {
      const int i = row * p.points_per_line + col;
      const Eigen::Vector3d dir = ExpectedRay(p, row, col);
      const double t_plane = dir.x() > 1e-9 ? d / dir.x() : INFINITY;
      const Eigen::Vector3d q = Eigen::Vector3d(0, 0, h) + t_plane * dir;
      const bool inside = std::abs(q.y()) < half - 1e-6 && std::abs(q.z() - h) < half - 1e-6;
      const bool outside = std::abs(q.y()) > half + 1e-6 || std::abs(q.z() - h) > half + 1e-6;
      const double t_floor = dir.z() < 0 ? h / -dir.z() : INFINITY;
      if (t_plane < INFINITY && inside && t_plane < t_floor - 1e-6) {
        ASSERT_TRUE(scan->scan.IsValid(i)) << row << "," << col;
        EXPECT_EQ(scan->kind[i], SurfaceKind::kObject);
        EXPECT_EQ(scan->instance[i], 1);
        EXPECT_NEAR(scan->scan.points[i].cast<double>().norm(), t_plane, 1e-5);
        // The plane's normal, turned to face the scanner.
        EXPECT_NEAR(scan->normal[i].x(), -1.0, 1e-6);
        ++on_plane;
      } else if (t_plane == INFINITY || outside || t_floor < t_plane - 1e-6) {
        EXPECT_NE(scan->kind[i], SurfaceKind::kObject) << row << "," << col;
      }
    }
  }
  EXPECT_GT(on_plane, 3000);
}

TEST(EmbreeScannerTest, TiltedPlaneMatchesRayPlaneDistance) {
  // A plane through c with normal n (leaning back by 30 deg, turned by 20 deg):
  // t = n.(c - o) / n.d.
  const Eigen::Vector3d o(0.3, -0.2, 0.8), c(3.0, 0.5, 1.2);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-30 * kPi / 180, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::Vector3d n = r.col(0), u = r.col(1), v = r.col(2);
  SyntheticScene base;
  base.floor.point.z() = -5.0;  // far below: only the plane is hit ahead
  Result<SyntheticScene> scene =
      WithMeshes(base, {{Share(Square(c, u, v, 1.0)), Eigen::Affine3d::Identity(), "p"}});
  ASSERT_TRUE(scene.ok());
  const SyntheticScanner::Params p = ExactScannerParams(361, 500);
  Result<SyntheticScan> scan = SyntheticScanner(p).Capture(*scene, At(o), 1);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  int hits = 0;
  for (int i = 0; i < scan->scan.size(); ++i) {
    if (scan->kind[i] != SurfaceKind::kObject) continue;
    const Eigen::Vector3d dir = ExpectedRay(p, i / p.points_per_line, i % p.points_per_line);
    const double t = n.dot(c - o) / n.dot(dir);
    EXPECT_NEAR(scan->scan.points[i].cast<double>().norm(), t, 1e-5);
    EXPECT_NEAR(std::abs(scan->normal[i].cast<double>().dot(n)), 1.0, 1e-6);
    EXPECT_LT(scan->normal[i].cast<double>().dot(dir), 0.0);  // faces the scanner
    const Eigen::Vector3d q = o + t * dir - c;
    EXPECT_LE(std::abs(q.dot(u)), 1.0 + 1e-6);
    EXPECT_LE(std::abs(q.dot(v)), 1.0 + 1e-6);
    ++hits;
  }
  EXPECT_GT(hits, 2000);
}

// The same box as an analytic OrientedBox (scene a) and as a 12-triangle mesh (scene b).
struct BoxPair {
  SyntheticScene analytic, mesh;
};
BoxPair MakeBoxPair(const Eigen::Vector3d& center, const Eigen::Vector3d& half,
                    const Eigen::Quaterniond& q) {
  BoxPair pair;
  pair.analytic.walls = SceneWalls{};
  pair.analytic.walls->center = Eigen::Vector2d(1.0, 0.5);
  pair.analytic.ceiling = SceneCeiling{};
  pair.mesh = pair.analytic;
  pair.analytic.objects.push_back({"box", {OrientedBox{center, half, q}}});
  Eigen::Affine3d t = Eigen::Translation3d(center) * q;
  Result<SyntheticScene> with = WithMeshes(pair.mesh, {{Share(MakeBoxMesh(half)), t, "box"}});
  EXPECT_TRUE(with.ok());
  pair.mesh = *with;
  return pair;
}

TEST(EmbreeScannerTest, MeshBoxScansLikeTheAnalyticBox) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  const BoxPair pair = MakeBoxPair({2.5, 0.4, 0.6}, {0.3, 0.5, 0.45}, q);
  SyntheticScanner::Params p = ExactScannerParams(361, 500);
  p.range_noise_sigma_m = 0.01;  // same seed: the same noise on both
  p.dropout_probability = 0.05;
  const SyntheticScanner scanner(p);
  const Pose pose = ScannerPoseOnFloor(pair.analytic.floor, {0, 0}, 0.5, Degrees(5), Degrees(3));
  Result<SyntheticScan> a = scanner.Capture(pair.analytic, pose, 42);
  Result<SyntheticScan> b = scanner.Capture(pair.mesh, pose, 42);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->instance_class, b->instance_class);
  int object_cells = 0, differing_kind = 0;
  for (int i = 0; i < a->scan.size(); ++i) {
    ASSERT_EQ(a->scan.IsValid(i), b->scan.IsValid(i)) << i;
    if (a->kind[i] != b->kind[i]) {
      ++differing_kind;  // only a ray grazing the box's silhouette may differ
      continue;
    }
    if (!a->scan.IsValid(i)) continue;
    EXPECT_EQ(a->instance[i], b->instance[i]);
    EXPECT_LT((a->scan.points[i] - b->scan.points[i]).norm(), 1e-4) << i;
    if (a->kind[i] == SurfaceKind::kObject) {
      ++object_cells;
      EXPECT_GT(a->normal[i].dot(b->normal[i]), 1.0 - 1e-4) << i;
    }
  }
  EXPECT_GT(object_cells, 3000);
  EXPECT_LE(differing_kind, 3);
}

TEST(EmbreeScannerTest, NearestOfAnalyticAndMeshWinsAndIdsFollowTheObjects) {
  // Analytic box at x = 2 hides the left half of a mesh box at x = 4; a second mesh
  // box stands alone on the right. Ids: analytic 1, meshes 2 and 3.
  SyntheticScene base;
  base.objects.push_back(
      {"front", {OrientedBox{{2.0, 0.65, 0.5}, {0.1, 0.6, 0.5}, Eigen::Quaterniond::Identity()}}});
  const auto box = Share(MakeBoxMesh({0.1, 1.0, 0.5}));
  Result<SyntheticScene> scene =
      WithMeshes(base, {{box, Eigen::Affine3d(Eigen::Translation3d(4.0, 0.0, 0.5)), "back"},
                        {box, Eigen::Affine3d(Eigen::Translation3d(3.0, -3.0, 0.5)), "side"}});
  ASSERT_TRUE(scene.ok());
  const SyntheticScanner::Params p = ExactScannerParams(361, 250);
  Result<SyntheticScan> scan = SyntheticScanner(p).Capture(*scene, At({0, 0, 0.5}), 1);
  ASSERT_TRUE(scan.ok());
  EXPECT_EQ(scan->instance_class, (std::vector<std::string>{"", "front", "back", "side"}));
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < scan->scan.size(); ++i) {
    if (scan->kind[i] != SurfaceKind::kObject) continue;
    const int id = scan->instance[i];
    ASSERT_TRUE(id >= 1 && id <= 3);
    ++counts[id];
    const Eigen::Vector3d dir = ExpectedRay(p, i / p.points_per_line, i % p.points_per_line);
    const Eigen::Vector3d q = scan->scan.points[i].cast<double>();
    EXPECT_LT((q.normalized() - dir).norm(), 1e-6);  // along its own ray
    // The faces the scanner can see: the front box's x = 1.9 and y = 0.05, the back
    // box's x = 3.9 (the scanner is between its sides, below its top).
    if (id == 1) {
      EXPECT_TRUE(std::abs(q.x() - 1.9) < 1e-5 || std::abs(q.y() - 0.05) < 1e-5) << q.transpose();
    } else if (id == 2) {
      EXPECT_NEAR(q.x(), 3.9, 1e-5);
    }
    // The analytic box covers y in [0.05, 1.25] at x = 1.9: a mesh point behind it there
    // would mean the farther surface won.
    if (id == 2) {
      const double y_at_front = 1.9 * dir.y() / dir.x();
      const double z_at_front = 0.5 + 1.9 * dir.z() / dir.x();
      EXPECT_FALSE(y_at_front > 0.05 + 1e-3 && y_at_front < 1.25 - 1e-3 && z_at_front > 1e-3 &&
                   z_at_front < 1.0 - 1e-3);
    }
  }
  EXPECT_GT(counts[1], 100);
  EXPECT_GT(counts[2], 100);
  EXPECT_GT(counts[3], 100);
}

TEST(EmbreeScannerTest, CaptureIsThreadSafeWithExternalGeometry) {
  const BoxPair pair =
      MakeBoxPair({3.0, -0.5, 0.5}, {0.4, 0.4, 0.5}, Eigen::Quaterniond::Identity());
  const SyntheticScanner scanner(ExactScannerParams(181, 250));
  const Pose pose = At({0, 0, 0.5});
  Result<SyntheticScan> reference = scanner.Capture(pair.mesh, pose, 3);
  ASSERT_TRUE(reference.ok());
  std::vector<std::vector<uint8_t>> valid(2);
  std::vector<std::vector<int32_t>> instance(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      Result<SyntheticScan> s = scanner.Capture(pair.mesh, pose, 3);
      if (!s.ok()) return;
      valid[t] = s->scan.valid;
      instance[t] = s->instance;
    });
  }
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 2; ++t) {
    EXPECT_EQ(valid[t], reference->scan.valid);
    EXPECT_EQ(instance[t], reference->instance);
  }
}

// An ExternalGeometry written here without Embree: a plane x = 3 that reports object
// `object` (to check the contract guard).
class FakePlane final : public ExternalGeometry {
 public:
  explicit FakePlane(int object) : object_(object) {}
  int num_objects() const override { return 1; }
  std::string class_name(int) const override { return "fake"; }
  std::optional<Hit> Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                               double max_distance) const override {
    if (d.x() <= 0.0) return std::nullopt;
    const double t = (3.0 - o.x()) / d.x();
    if (!(t > 0.0 && t <= max_distance)) return std::nullopt;
    return Hit{t, Eigen::Vector3d::UnitX(), object_};
  }

 private:
  int object_;
};

TEST(ExternalGeometryTest, LibraryTakesTheExternalHitAndGuardsTheContract) {
  SyntheticScene scene;
  scene.external = std::make_shared<FakePlane>(0);
  const SyntheticScanner::Params p = ExactScannerParams();
  Result<SyntheticScan> scan = SyntheticScanner(p).Capture(scene, At({0, 0, 1}), 1);
  ASSERT_TRUE(scan.ok());
  const int centre = (p.lines / 2) * p.points_per_line + p.points_per_line / 2;
  EXPECT_EQ(scan->kind[centre], SurfaceKind::kObject);
  EXPECT_EQ(scan->instance[centre], 1);
  EXPECT_EQ(scan->instance_class[1], "fake");
  EXPECT_NEAR(scan->scan.points[centre].norm(),
              3.0 / ExpectedRay(p, p.lines / 2, p.points_per_line / 2).x(), 1e-6);
  EXPECT_NEAR(scan->normal[centre].x(), -1.0, 1e-6);

  scene.external = std::make_shared<FakePlane>(5);  // not one of its objects
  Result<SyntheticScan> bad = SyntheticScanner(p).Capture(scene, At({0, 0, 1}), 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInternal);
  EXPECT_NE(bad.status().message().find("scene.external"), std::string::npos);
}

TEST(EmbreeGeometryTest, BuildRejectsBadInstances) {
  Result<std::shared_ptr<const EmbreeGeometry>> null_mesh =
      EmbreeGeometry::Build({{nullptr, Eigen::Affine3d::Identity(), "x"}});
  ASSERT_FALSE(null_mesh.ok());
  EXPECT_NE(null_mesh.status().message().find("instances[0]"), std::string::npos);
  TriangleMesh broken = MakeBoxMesh({1, 1, 1});
  broken.triangles[3] = {0, 1, 99};
  Result<std::shared_ptr<const EmbreeGeometry>> bad_index =
      EmbreeGeometry::Build({{Share(broken), Eigen::Affine3d::Identity(), "x"}});
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.status().message().find("triangles[3]"), std::string::npos);
  EmbreeGeometry::Params params;
  params.build_threads = -1;
  EXPECT_NE(params.Validate().message().find("build_threads"), std::string::npos);
  // No instances: a valid, empty geometry.
  Result<std::shared_ptr<const EmbreeGeometry>> empty = EmbreeGeometry::Build({});
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE((*empty)->Intersect({0, 0, 0}, {1, 0, 0}, 100.0).has_value());
}

}  // namespace
}  // namespace silhouette::sim
