#include "silhouette/synth/demo_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace silhouette {
namespace {

// Lowest and highest z of an object's parts.
std::pair<double, double> ZExtent(const SceneObject& obj) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Primitive& part : obj.parts) {
    if (const auto* s = std::get_if<Sphere>(&part)) {
      lo = std::min(lo, s->center.z() - s->radius_m);
      hi = std::max(hi, s->center.z() + s->radius_m);
    } else if (const auto* c = std::get_if<Capsule>(&part)) {
      lo = std::min({lo, c->a.z() - c->radius_m, c->b.z() - c->radius_m});
      hi = std::max({hi, c->a.z() + c->radius_m, c->b.z() + c->radius_m});
    } else if (const auto* v = std::get_if<VerticalCylinder>(&part)) {
      lo = std::min(lo, v->base_center.z());
      hi = std::max(hi, v->base_center.z() + v->height_m);
    } else {
      const auto& b = std::get<OrientedBox>(part);
      const Eigen::Matrix3d r = b.orientation.toRotationMatrix();
      const double half_z = (r.row(2).cwiseAbs() * b.half_extents_m)(0);
      lo = std::min(lo, b.center.z() - half_z);
      hi = std::max(hi, b.center.z() + half_z);
    }
  }
  return {lo, hi};
}

TEST(DemoScenesTest, PersonStandsOnTheFloorAtItsHeightWithLegsApart) {
  SyntheticScene scene;
  scene.floor.normal = Eigen::Vector3d(0.05, -0.03, 1.0);
  const int id = AddPerson(scene, {3.0, 1.0}, Degrees(40), 1.80);
  ASSERT_EQ(id, 1);
  const SceneObject& person = scene.objects[0];
  EXPECT_EQ(person.class_name, kDemoClassName);
  // 2 shoes, 2 legs, 2 arms, torso, neck, head.
  EXPECT_EQ(person.parts.size(), 9u);
  const auto [lo, hi] = ZExtent(person);
  EXPECT_NEAR(hi, scene.floor.HeightAt(3.0, 1.0) + 1.80, 1e-9);
  // Shoes rest on the floor at their lowest corner, no gap anywhere.
  for (int k : {0, 3}) {
    const auto& shoe = std::get<OrientedBox>(person.parts[k]);
    const double base = shoe.center.z() - shoe.half_extents_m.z();
    EXPECT_LE(base, scene.floor.HeightAt(shoe.center.x(), shoe.center.y()));
    EXPECT_GT(base, scene.floor.HeightAt(shoe.center.x(), shoe.center.y()) - 0.02);
  }
  EXPECT_LT(lo, scene.floor.HeightAt(3.0, 1.0));
  const auto& left = std::get<OrientedBox>(person.parts[0]);
  const auto& right = std::get<OrientedBox>(person.parts[3]);
  EXPECT_NEAR((left.center - right.center).head<2>().norm(), 0.36 * 1.80 / 1.75, 1e-9);
}

TEST(DemoScenesTest, BoxCylinderChairStandOnTheFloor) {
  SyntheticScene scene;
  scene.floor.normal = Eigen::Vector3d(0.1, 0.0, 1.0);
  EXPECT_EQ(AddBox(scene, {0.5, 0.4, 0.6}, {2.0, 0.0}, Degrees(30)), 1);
  EXPECT_EQ(AddCylinder(scene, 0.2, 0.9, {3.0, 1.0}), 2);
  EXPECT_EQ(AddChair(scene, {4.0, -1.0}, Degrees(-20)), 3);
  EXPECT_EQ(scene.objects[0].class_name, "box");
  EXPECT_EQ(scene.objects[1].class_name, "cylinder");
  EXPECT_EQ(scene.objects[2].class_name, "chair");
  const auto [box_lo, box_hi] = ZExtent(scene.objects[0]);
  EXPECT_NEAR(box_hi - box_lo, 0.6, 1e-9);
  EXPECT_LE(box_lo, scene.floor.HeightAt(2.0, 0.0));
  const auto [cyl_lo, cyl_hi] = ZExtent(scene.objects[1]);
  EXPECT_NEAR(cyl_hi - cyl_lo, 0.9, 1e-9);
  EXPECT_LE(cyl_lo, scene.floor.HeightAt(3.0, 1.0) - 0.2 * 0.1 + 1e-9);
  const auto [chair_lo, chair_hi] = ZExtent(scene.objects[2]);
  EXPECT_NEAR(chair_hi - chair_lo, 0.89, 1e-9);
}

TEST(DemoScenesTest, SameIndexAndSeedSameSceneOthersDiffer) {
  const DemoScene a = MakeDemoScene(3, 11);
  const DemoScene b = MakeDemoScene(3, 11);
  const DemoScene c = MakeDemoScene(4, 11);
  const DemoScene d = MakeDemoScene(3, 12);
  ASSERT_EQ(a.scene.objects.size(), b.scene.objects.size());
  auto head = [](const DemoScene& s) {
    return std::get<Sphere>(s.scene.objects[s.person_instance - 1].parts.back()).center;
  };
  EXPECT_EQ(head(a), head(b));
  EXPECT_NE(head(a), head(c));
  EXPECT_NE(head(a), head(d));
}

TEST(DemoScenesTest, ScenesFollowTheirRecipe) {
  for (int index = 0; index < 40; ++index) {
    const DemoScene demo = MakeDemoScene(index, 2006);
    const SyntheticScene& scene = demo.scene;
    ASSERT_TRUE(scene.walls.has_value());
    ASSERT_TRUE(scene.ceiling.has_value());
    EXPECT_LT(std::acos(scene.floor.normal.normalized().z()), 2.0 * std::numbers::pi / 180 + 1e-9);
    ASSERT_GE(demo.person_instance, 1);
    const SceneObject& person = scene.objects[demo.person_instance - 1];
    EXPECT_EQ(person.class_name, "person");
    const Eigen::Vector3d head = std::get<Sphere>(person.parts.back()).center;
    const double range = head.head<2>().norm();
    EXPECT_GE(range, 2.0);
    EXPECT_LE(range, 6.0);
    EXPECT_LE(std::abs(std::atan2(head.y(), head.x())), 35.0 * std::numbers::pi / 180 + 1e-9);
    const int distractors = static_cast<int>(scene.objects.size()) - 1;
    EXPECT_GE(distractors, 1) << index;
    EXPECT_LE(distractors, 3);
    EXPECT_NEAR(demo.scanner_pose.position.z(), scene.floor.HeightAt(0, 0) + 0.5, 1e-12);
  }
}

TEST(DemoScenesTest, TrainingScansMarkTheVisiblePerson) {
  SyntheticScanner::Params params;
  Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(6, 2006, params);
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  ASSERT_EQ(scans->size(), 6u);
  int min_marked = 1 << 30;
  for (const DemoTrainingScan& t : *scans) {
    EXPECT_EQ(t.class_name, "person");
    EXPECT_EQ(t.scan.width, 361);
    EXPECT_EQ(t.scan.height, 500);
    ASSERT_TRUE(t.scan.Validate().ok());
    ASSERT_EQ(t.marked.size(), t.scan.points.size());
    int marked = 0;
    for (size_t i = 0; i < t.marked.size(); ++i) {
      if (t.marked[i]) {
        EXPECT_TRUE(t.scan.valid[i]);
        ++marked;
      }
    }
    min_marked = std::min(min_marked, marked);
  }
  // A person 2-6 m away covers roughly 15-40 deg of elevation and 5-15 deg of azimuth: at 6 m some
  // 70 rows by 10 columns, half of them filled.
  EXPECT_GT(min_marked, 200);
  std::printf("demo training scans: fewest person points %d\n", min_marked);
  EXPECT_EQ(MakeDemoTrainingScans(-1, 1).status().code(), StatusCode::kInvalidArgument);
  params.lines = 0;
  EXPECT_EQ(MakeDemoTrainingScans(1, 1, params).status().code(), StatusCode::kInvalidArgument);
}

TEST(DemoScenesTest, DistractorsNeverHideThePerson) {
  SyntheticScanner::Params params;
  params.points_per_line = 181;
  params.lines = 250;
  Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(30, 77, params);
  ASSERT_TRUE(scans.ok());
  for (size_t k = 0; k < scans->size(); ++k) {
    const DemoScene demo = MakeDemoScene(static_cast<int>(k), 77);
    // The head and the torso top row stay visible: some marked point lies above 1.3 m.
    const DemoTrainingScan& t = (*scans)[k];
    double top = -1;
    for (size_t i = 0; i < t.marked.size(); ++i) {
      if (t.marked[i]) {
        top = std::max(top, (t.scan.pose.ToIsometry() * t.scan.points[i].cast<double>()).z());
      }
    }
    EXPECT_GT(top - demo.scene.floor.HeightAt(0, 0), 1.3) << "scene " << k;
  }
}

}  // namespace
}  // namespace silhouette
