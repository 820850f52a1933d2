// Seeded mesh scenes (tools/sim/mesh_scenes.h) on the shared catalogue: determinism,
// ground truth (every object point lies on its own mesh; labels name the placed
// classes), model selection, placement rules, and the point count of a real person
// mesh at 3 m against its bounding box's cell count computed here.
#include "tools/sim/mesh_scenes.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "tests/testing/scanner_fixtures.h"
#include "tools/sim/scan_labels.h"

namespace silhouette::sim {
namespace {

using testing::ExactScannerParams;

constexpr double kPi = std::numbers::pi;
const std::string kData = SILHOUETTE_SHARED_DATA;

// Distance from p to triangle abc (closest point by regions, Ericson, Real-Time
// Collision Detection 5.1.5), written here independently of the scanner.
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double DistanceToMesh(const Eigen::Vector3d& p, const TriangleMesh& mesh) {
  double best = INFINITY;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    best = std::min(best, PointTriangleDistance(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                                mesh.vertices[t[2]]));
  }
  return best;
}

// Distance from object-frame point q to the box [-s/2, s/2] x [-s/2, s/2] x [0, s.z].
double DistanceToBox(const Eigen::Vector3d& q, const Eigen::Vector3d& s) {
  const Eigen::Vector3d c(0, 0, 0.5 * s.z());
  return ((q - c).cwiseAbs() - 0.5 * s).cwiseMax(0.0).norm();
}

class MeshScenesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kData + "/meshes_sweethome3d/catalog.tsv")) return;
    Result<MeshCatalog> catalog = MeshCatalog::LoadSharedData(kData);
    if (catalog.ok()) {
      catalog_ = new MeshCatalog(std::move(*catalog));
    } else {
      load_error_ = new std::string(catalog.status().ToString());
    }
  }
  static void TearDownTestSuite() {
    delete catalog_;
    catalog_ = nullptr;
    delete load_error_;
    load_error_ = nullptr;
  }
  void SetUp() override {
    // Present but unreadable data fails; only missing data skips.
    if (load_error_ != nullptr) FAIL() << "shared meshes present but not loaded: " << *load_error_;
    if (catalog_ == nullptr) GTEST_SKIP() << "shared meshes not present";
  }
  static MeshCatalog* catalog_;
  static std::string* load_error_;  // set when the data is present but does not load
};
MeshCatalog* MeshScenesTest::catalog_ = nullptr;
std::string* MeshScenesTest::load_error_ = nullptr;

TEST(MeshSceneParamsTest, ValidateNamesTheBadField) {
  EXPECT_TRUE(MeshSceneParams{}.Validate().ok());
  auto message = [](auto mutate) {
    MeshSceneParams p;
    mutate(p);
    const Status st = p.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    return st.message();
  };
  EXPECT_NE(message([](auto& p) { p.num_objects = -1; }).find("num_objects"), std::string::npos);
  EXPECT_NE(message([](auto& p) {
              p.num_objects = 1;
              p.required_classes = {"person", "chair"};
            }).find("num_objects"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.min_range_m = 0; }).find("min_range_m"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.max_floor_tilt = Degrees(45); }).find("max_floor_tilt"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.scanner_height_m = 3.5; }).find("ceiling"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.room_min_size_m.x() = 20; }).find("room_"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.placement_attempts = 0; }).find("placement_attempts"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.embree.build_threads = -2; }).find("build_threads"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.ceiling_probability = 1.5; }).find("ceiling_probability"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.carry_probability = -1; }).find("carry_probability"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.short_min_height_m = 2; }).find("short_min_height_m"),
            std::string::npos);
}

TEST_F(MeshScenesTest, SameSeedSameSceneAndScan) {
  MeshSceneParams params;
  params.floor = FloorShape::kUneven;
  params.required_classes = {"person"};
  const SyntheticScanner scanner(ExactScannerParams(181, 250));
  Result<MeshSceneSample> a = MakeMeshScene(params, *catalog_, 17);
  Result<MeshSceneSample> b = MakeMeshScene(params, *catalog_, 17);
  Result<MeshSceneSample> c = MakeMeshScene(params, *catalog_, 18);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.status().ToString();
  ASSERT_EQ(a->objects.size(), b->objects.size());
  for (size_t i = 0; i < a->objects.size(); ++i) {
    EXPECT_EQ(a->objects[i].model_id, b->objects[i].model_id);
    EXPECT_TRUE(a->objects[i].world_from_object.isApprox(b->objects[i].world_from_object, 0.0));
  }
  Result<SyntheticScan> sa = scanner.Capture(a->scene, a->scanner_pose, 5);
  Result<SyntheticScan> sb = scanner.Capture(b->scene, b->scanner_pose, 5);
  Result<SyntheticScan> sc = scanner.Capture(c->scene, c->scanner_pose, 5);
  ASSERT_TRUE(sa.ok() && sb.ok() && sc.ok());
  EXPECT_EQ(sa->scan.valid, sb->scan.valid);
  EXPECT_EQ(sa->instance, sb->instance);
  EXPECT_EQ(sa->instance_class, sb->instance_class);
  int same_points = 0;
  for (int i = 0; i < sa->scan.size(); ++i) {
    same_points += sa->scan.IsValid(i) && sa->scan.points[i] == sb->scan.points[i];
  }
  EXPECT_EQ(same_points, sa->scan.CountValid());
  EXPECT_NE(sa->instance, sc->instance);  // another seed, another scene
}

TEST_F(MeshScenesTest, ObjectPointsLieOnTheirOwnMeshAndLabelsNameTheirClass) {
  MeshSceneParams params;
  params.num_objects = 6;
  params.required_classes = {"person", "chair"};
  params.floor = FloorShape::kTilted;
  const SyntheticScanner scanner(ExactScannerParams(361, 500));
  for (uint64_t seed : {1u, 2u, 3u}) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok()) << sample.status().ToString();
    Result<SyntheticScan> scan = scanner.Capture(sample->scene, sample->scanner_pose, seed);
    ASSERT_TRUE(scan.ok());
    ASSERT_EQ(scan->instance_class.size(), sample->objects.size() + 1);
    EXPECT_EQ(sample->objects[0].class_name, "person");
    EXPECT_EQ(sample->objects[1].class_name, "chair");
    const Eigen::Isometry3d world_from_scanner = scan->scan.pose.ToIsometry();
    std::vector<int> checked(sample->objects.size() + 1, 0);
    for (int i = 0; i < scan->scan.size(); ++i) {
      if (scan->kind[i] != SurfaceKind::kObject) continue;
      const int id = scan->instance[i];
      ASSERT_GE(id, 1);
      ASSERT_LE(id, static_cast<int>(sample->objects.size()));
      const PlacedObject& obj = sample->objects[id - 1];
      ASSERT_EQ(obj.instance_id, id);
      EXPECT_EQ(scan->instance_class[id], obj.class_name);
      const Eigen::Vector3d q = obj.world_from_object.inverse() *
                                (world_from_scanner * scan->scan.points[i].cast<double>());
      EXPECT_LT(DistanceToBox(q, obj.size_m), 1e-5) << obj.model_id;
      // Every 7th point also against the mesh itself (float points: ~1e-6 m at 7 m).
      if (checked[id]++ % 7 == 0) {
        EXPECT_LT(DistanceToMesh(q, *obj.mesh), 1e-5) << obj.model_id;
      }
    }
    // The labels file says the same as the scan's ground truth.
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("silhouette_labels_" + std::to_string(::getpid())))
                                 .string();
    ASSERT_TRUE(WriteLabels(*scan, path).ok());
    Result<std::vector<CellLabel>> labels = ReadLabels(path);
    std::filesystem::remove(path);
    ASSERT_TRUE(labels.ok());
    ASSERT_EQ(labels->size(), static_cast<size_t>(scan->scan.size()));
    for (int i = 0; i < scan->scan.size(); ++i) {
      const CellLabel& l = (*labels)[i];
      ASSERT_EQ(l.kind, scan->kind[i]);
      ASSERT_EQ(l.instance, scan->instance[i]);
      ASSERT_EQ(l.class_name, l.instance == 0 ? "-" : sample->objects[l.instance - 1].class_name);
      if (!scan->scan.IsValid(i)) {
        ASSERT_EQ(l.kind, SurfaceKind::kNone);
      }
    }
  }
}

TEST_F(MeshScenesTest, PlacementKeepsFootprintsApartAndInsideTheRoom) {
  MeshSceneParams params;
  params.num_objects = 8;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok());
    const SceneWalls& walls = *sample->scene.walls;
    for (const PlacedObject& obj : sample->objects) {
      EXPECT_NE(std::find(params.classes.begin(), params.classes.end(), obj.class_name),
                params.classes.end());
      const Eigen::Vector3d c = obj.world_from_object.translation();
      const double range = c.head<2>().norm();
      EXPECT_GE(range, params.min_range_m - 1e-9);
      EXPECT_LE(range, params.max_range_m + 1e-9);
      EXPECT_LE(std::abs(std::atan2(c.y(), c.x())), params.max_azimuth.radians() + 1e-9);
      // Upright; the base touches the floor (lowest point under the footprint).
      EXPECT_NEAR(obj.world_from_object.rotation()(2, 2), 1.0, 1e-12);
      // Every corner of the box at least clearance inside the walls.
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d corner =
            obj.world_from_object * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * obj.size_m.x(),
                                                    (k & 2 ? 0.5 : -0.5) * obj.size_m.y(), 0.0);
        EXPECT_LT(((corner.head<2>() - walls.center).cwiseAbs() - 0.5 * walls.size_m).maxCoeff(),
                  -params.clearance_m + 1e-9);
      }
    }
    // No two boxes intersect: a sample of points of each box is outside every other.
    for (const PlacedObject& a : sample->objects) {
      for (const PlacedObject& b : sample->objects) {
        if (&a == &b) continue;
        for (double fx : {-0.5, 0.0, 0.5}) {
          for (double fy : {-0.5, 0.0, 0.5}) {
            const Eigen::Vector3d p =
                a.world_from_object * Eigen::Vector3d(fx * a.size_m.x(), fy * a.size_m.y(), 0.0);
            const Eigen::Vector3d q = b.world_from_object.inverse() * p;
            EXPECT_FALSE(std::abs(q.x()) < 0.5 * b.size_m.x() &&
                         std::abs(q.y()) < 0.5 * b.size_m.y())
                << a.model_id << " inside " << b.model_id << " (seed " << seed << ")";
          }
        }
      }
    }
  }
}

TEST_F(MeshScenesTest, ModelIdsChooseWhichMeshesAreUsed) {
  const std::vector<std::string> persons = catalog_->ModelIds("person");
  ASSERT_GE(persons.size(), 4u);
  const std::vector<std::string> train(persons.begin(), persons.begin() + 3);
  MeshSceneParams params;
  params.classes = {"person"};
  params.num_objects = 4;
  params.model_ids = train;
  std::set<std::string> used;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok());
    for (const PlacedObject& obj : sample->objects) used.insert(obj.model_id);
  }
  EXPECT_EQ(used, std::set<std::string>(train.begin(), train.end()));

  params.model_ids = {"person/no_such.obj"};
  EXPECT_EQ(MakeMeshScene(params, *catalog_, 1).status().code(), StatusCode::kInvalidArgument);
  params.model_ids = {catalog_->ModelIds("chair")[0]};
  params.required_classes = {"person"};  // no allowed person model
  EXPECT_EQ(MakeMeshScene(params, *catalog_, 1).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(MeshScenesTest, RequiredObjectCanBeKeptUnoccluded) {
  MeshSceneParams params;
  params.required_classes = {"person"};
  params.num_objects = 8;
  params.occlude_required = false;
  const SyntheticScanner scanner(ExactScannerParams(181, 250));
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok());
    Result<SyntheticScan> scan = scanner.Capture(sample->scene, sample->scanner_pose, 1);
    ASSERT_TRUE(scan.ok());
    // Nothing in front: the person's points are all it would show alone.
    std::vector<MeshInstance> one = {
        {sample->objects[0].mesh, Eigen::Affine3d(sample->objects[0].world_from_object.matrix()),
         "person"}};
    Result<SyntheticScene> scene = WithMeshes(sample->scene, one);
    ASSERT_TRUE(scene.ok());
    Result<SyntheticScan> solo = scanner.Capture(*scene, sample->scanner_pose, 1);
    ASSERT_TRUE(solo.ok());
    int with_others = 0, by_itself = 0;
    for (int i = 0; i < scan->scan.size(); ++i) {
      with_others += scan->kind[i] == SurfaceKind::kObject && scan->instance[i] == 1;
      by_itself += solo->kind[i] == SurfaceKind::kObject && solo->instance[i] == 1;
    }
    EXPECT_GT(by_itself, 0);
    EXPECT_EQ(with_others, by_itself) << "seed " << seed;
  }
}

TEST_F(MeshScenesTest, FloorShapesAndScannerPose) {
  MeshSceneParams params;
  params.num_objects = 0;
  params.scanner_height_m = 0.8;
  params.scanner_pitch = Degrees(10);
  params.floor = FloorShape::kFlat;
  Result<MeshSceneSample> flat = MakeMeshScene(params, *catalog_, 4);
  ASSERT_TRUE(flat.ok());
  EXPECT_TRUE(flat->scene.floor.normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(flat->scene.floor.undulations.empty());
  EXPECT_NEAR(flat->scanner_pose.position.z(), 0.8, 1e-12);
  // Pitch 10 deg down: the scanner's x axis points 10 deg below the horizon.
  const Eigen::Vector3d x_axis = flat->scanner_pose.orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::asin(-x_axis.z()), 10.0 * kPi / 180.0, 1e-12);
  params.floor = FloorShape::kTilted;
  params.max_floor_tilt = Degrees(3);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Result<MeshSceneSample> tilted = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(tilted.ok());
    const double tilt = std::acos(tilted->scene.floor.normal.normalized().z());
    EXPECT_LE(tilt, 3.0 * kPi / 180.0 + 1e-12);
    EXPECT_TRUE(tilted->scene.floor.undulations.empty());
  }
  params.floor = FloorShape::kUneven;
  Result<MeshSceneSample> uneven = MakeMeshScene(params, *catalog_, 4);
  ASSERT_TRUE(uneven.ok());
  EXPECT_EQ(uneven->scene.floor.undulations.size(), 2u);
}

TEST_F(MeshScenesTest, RequiredVariationsShortCarryingInContact) {
  MeshSceneParams params;
  params.required_classes = {"person"};
  params.classes = {"chair", "table", "desk", "bookshelf"};
  // Standing persons (a lying one scaled to 1-1.5 m would not fit) and the clutter.
  for (const std::string& id : catalog_->ModelIds("person")) {
    if (catalog_->Find(id)->size_m.z() > 1.5) params.model_ids.push_back(id);
  }
  for (const char* c : {"chair", "table", "desk", "bookshelf", "cup", "bottle"}) {
    for (const std::string& id : catalog_->ModelIds(c)) params.model_ids.push_back(id);
  }
  params.num_objects = 5;
  params.required_short_probability = 1;
  params.carry_probability = 1;
  params.required_contact_probability = 1;
  int wall_contacts = 0, object_contacts = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok()) << sample.status().ToString();
    const PlacedObject* person = nullptr;
    const PlacedObject* held = nullptr;
    for (const PlacedObject& o : sample->objects) {
      if (o.class_name == "person") person = &o;
    }
    ASSERT_NE(person, nullptr);
    for (const PlacedObject& o : sample->objects) {
      if (o.carried_by == person->instance_id) held = &o;
    }
    // Short: 1.0-1.5 m, the mesh scaled uniformly.
    EXPECT_GE(person->size_m.z(), 1.0 - 1e-9);
    EXPECT_LE(person->size_m.z(), 1.5 + 1e-9);
    EXPECT_NEAR(person->size_m.z(), person->scale * person->mesh->Bounds().sizes().z(), 1e-9);
    EXPECT_NEAR((person->WorldFromMesh().linear().col(2)).norm(), person->scale, 1e-12);
    // Carrying a cup or bottle at 40-60 % of its height, beside or before the body.
    ASSERT_NE(held, nullptr) << "seed " << seed;
    EXPECT_TRUE(held->class_name == "cup" || held->class_name == "bottle") << held->class_name;
    EXPECT_EQ(held->instance_id, person->instance_id + 1);
    const Eigen::Vector3d local =
        person->world_from_object.inverse() *
        (held->world_from_object * Eigen::Vector3d(0, 0, 0.5 * held->size_m.z()));
    EXPECT_GE(local.z(), 0.4 * person->size_m.z() - 1e-9);
    EXPECT_LE(local.z(), 0.6 * person->size_m.z() + 1e-9);
    EXPECT_LT(local.head<2>().norm(), 0.5 * person->size_m.head<2>().norm() + 0.2);
    // In contact: the person's box lies within 2 cm of a wall or of another box.
    EXPECT_TRUE(person->in_contact);
    const SceneWalls& walls = *sample->scene.walls;
    double wall_gap = 1e9;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d corner =
          person->world_from_object * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * person->size_m.x(),
                                                      (k & 2 ? 0.5 : -0.5) * person->size_m.y(), 0);
      wall_gap =
          std::min(wall_gap,
                   -((corner.head<2>() - walls.center).cwiseAbs() - 0.5 * walls.size_m).maxCoeff());
    }
    EXPECT_GT(wall_gap, -1e-9);  // inside the room
    if (wall_gap < 0.025) {
      ++wall_contacts;
      continue;
    }
    // Else another box within 2 cm: the distance of two disjoint rectangles is that of a
    // corner of one to the other.
    auto corners = [](const PlacedObject& o) {
      std::vector<Eigen::Vector3d> c;
      for (int k = 0; k < 4; ++k) {
        c.push_back(o.world_from_object * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * o.size_m.x(),
                                                          (k & 2 ? 0.5 : -0.5) * o.size_m.y(), 0));
      }
      return c;
    };
    auto to_box = [](const Eigen::Vector3d& p, const PlacedObject& o) {
      const Eigen::Vector3d q = o.world_from_object.inverse() * p;
      return (q.head<2>().cwiseAbs() - 0.5 * o.size_m.head<2>()).cwiseMax(0.0).norm();
    };
    bool touching = false;
    for (const PlacedObject& o : sample->objects) {
      if (&o == person || o.carried_by != 0) continue;
      double gap = 1e9;
      for (const Eigen::Vector3d& c : corners(*person)) gap = std::min(gap, to_box(c, o));
      for (const Eigen::Vector3d& c : corners(o)) gap = std::min(gap, to_box(c, *person));
      touching = touching || gap <= 0.02 + 1e-6;
    }
    EXPECT_TRUE(touching) << "seed " << seed << ": neither a wall nor an object within 2 cm";
    object_contacts += touching;
  }
  EXPECT_GT(wall_contacts, 0);
  EXPECT_GT(object_contacts, 0);
}

TEST_F(MeshScenesTest, CeilingShareAndScannerOnTheFloorNormal) {
  MeshSceneParams params;
  params.num_objects = 0;
  params.ceiling_probability = 0.5;
  params.floor = FloorShape::kTilted;
  params.max_floor_tilt = Degrees(5);
  params.scanner_follows_floor = true;
  int ceilings = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog_, seed);
    ASSERT_TRUE(sample.ok());
    ceilings += sample->scene.ceiling.has_value();
    const Eigen::Vector3d up = sample->scanner_pose.orientation * Eigen::Vector3d::UnitZ();
    EXPECT_TRUE(up.isApprox(sample->scene.floor.normal.normalized(), 1e-12));
    EXPECT_LE(std::acos(up.z()), 5.0 * kPi / 180.0 + 1e-12);
    const Eigen::Vector3d o = sample->scanner_pose.position;
    EXPECT_NEAR((o - Eigen::Vector3d(0, 0, sample->scene.floor.HeightAt(0, 0))).norm(),
                params.scanner_height_m, 1e-12);
  }
  EXPECT_GT(ceilings, 10);
  EXPECT_LT(ceilings, 30);
  params.ceiling_probability = 0;
  Result<MeshSceneSample> none = MakeMeshScene(params, *catalog_, 3);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->scene.ceiling.has_value());
}

TEST_F(MeshScenesTest, RealPersonAtThreeMetresGivesAPlausiblePointCount) {
  // A catalogue person facing the scanner 3 m ahead, alone on a flat floor, 361 x 500.
  // Expected: fewer points than rays that enter its bounding box (computed here by a
  // slab test), but a large part of them: a standing person fills roughly half of it.
  const SyntheticScanner::Params p = ExactScannerParams(361, 500);
  const SyntheticScanner scanner(p);
  for (const std::string id : {"person/KatorLegaz__male-01-suit/male-01-suit.obj",
                               "person/Reallusion__female01/female01.obj"}) {
    const MeshModel* model = catalog_->Find(id);
    ASSERT_NE(model, nullptr);
    Result<std::shared_ptr<const TriangleMesh>> mesh = catalog_->Mesh(*model);
    ASSERT_TRUE(mesh.ok());
    const Eigen::Affine3d pose =
        Eigen::Translation3d(3.0, 0.0, 0.0) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());
    Result<SyntheticScene> scene = WithMeshes(SyntheticScene{}, {{*mesh, pose, "person"}});
    ASSERT_TRUE(scene.ok());
    Pose scanner_pose;
    scanner_pose.position = Eigen::Vector3d(0, 0, 0.5);
    Result<SyntheticScan> scan = scanner.Capture(*scene, scanner_pose, 1);
    ASSERT_TRUE(scan.ok());
    int points = 0;
    for (int i = 0; i < scan->scan.size(); ++i) points += scan->kind[i] == SurfaceKind::kObject;
    // Rays into the person's world box (axis-aligned: the person is turned by 180 deg).
    const Eigen::Vector3d half = 0.5 * (*mesh)->Bounds().sizes();
    const Eigen::Vector3d centre(3.0, 0.0, half.z());
    int in_box = 0;
    for (int row = 0; row < p.lines; ++row) {
      for (int col = 0; col < p.points_per_line; ++col) {
        const Eigen::Vector3d d = scanner.RayDirection(row, col);
        double t0 = 0.0, t1 = INFINITY;
        for (int k = 0; k < 3; ++k) {
          const double o = scanner_pose.position[k] - centre[k];
          if (std::abs(d[k]) < 1e-12) {
            if (std::abs(o) > half[k]) t0 = INFINITY;
            continue;
          }
          double a = (-half[k] - o) / d[k], b = (half[k] - o) / d[k];
          if (a > b) std::swap(a, b);
          t0 = std::max(t0, a);
          t1 = std::min(t1, b);
        }
        in_box += t0 <= t1;
      }
    }
    EXPECT_GT(in_box, 2000) << id;
    EXPECT_LT(points, in_box) << id;
    EXPECT_GT(points, 0.3 * in_box) << id;
    EXPECT_LT(points, 0.8 * in_box) << id;
    RecordProperty(id, points);
  }
}

}  // namespace
}  // namespace silhouette::sim
