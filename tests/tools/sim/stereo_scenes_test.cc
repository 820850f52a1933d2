// The stereo evaluation scenes (tools/sim/stereo_scenes.h) on the shared catalogue:
// the 11 objects exist and are seen whole at the base step (the cup at every roll and
// yaw), a seed reproduces its
// images, occlusion is measured within the asked steps, scale moves the rig and grows
// the object, a half turn of roll is the image turned about the principal point, and
// distractors never hide the object. Rendered at 320x240 (fx halved: the same views)
// where the exact size does not matter, to keep the suite quick.
#include "tools/sim/stereo_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <set>

#include "tools/sim/mesh_extent.h"

namespace silhouette::sim {
namespace {

const std::string kData = SILHOUETTE_SHARED_DATA;

StereoRenderer QuarterRenderer() {
  StereoRenderer::Params p;
  p.width = 320;
  p.height = 240;
  p.focal_px = 262.5;
  return StereoRenderer(p);
}

class StereoScenesTest : public ::testing::Test {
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
  StereoSample Sample(const std::string& object, StereoCondition condition, int step, uint64_t seed,
                      const StereoRenderer& renderer, StereoSplit split = StereoSplit::kDevelopment,
                      const StereoSceneParams& params = {}) {
    const StereoObject* o = FindStereoObject(object, split);
    EXPECT_NE(o, nullptr) << object;
    Result<StereoSample> s = MakeStereoSample(*o, *StereoConditions::Step(condition, step),
                                              *catalog_, renderer, seed, params);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(*s) : StereoSample{};
  }
  static MeshCatalog* catalog_;
  static std::string* load_error_;  // set when the data is present but does not load
};
MeshCatalog* StereoScenesTest::catalog_ = nullptr;
std::string* StereoScenesTest::load_error_ = nullptr;

TEST(StereoSceneParamsTest, ValidateNamesTheBadField) {
  EXPECT_TRUE(StereoSceneParams{}.Validate().ok());
  StereoSceneParams p;
  p.max_base_distance_m = 0.1;
  EXPECT_NE(p.Validate().message().find("max_base_distance_m"), std::string::npos);
  p = StereoSceneParams{};
  p.occluder_depth_fraction = 1.0;
  EXPECT_NE(p.Validate().message().find("occluder_depth_fraction"), std::string::npos);
}

TEST(StereoSceneParamsTest, BaseDistanceFitsTheFrontalBox) {
  const StereoCalibration c = StereoRenderer(StereoRenderer::Params{}).calibration();
  const StereoSceneParams p;
  // A box 0.1 deep, 0.1 wide, 0.5 high (base at z = 0): at 2x its near face (Z / 2 -
  // 0.05 away) spans 0.9 of the 480 px height: 525 * 0.5 / (Z / 2 - 0.05) = 432.
  const TriangleMesh tall = Transformed(MakeBoxMesh({0.05, 0.05, 0.25}),
                                        Eigen::Affine3d(Eigen::Translation3d(0, 0, 0.25)));
  EXPECT_NEAR(StereoBaseDistance(tall, c, p), 0.1 + 525.0 * 0.5 / 216.0, 1e-6);
  // Tiny: the near clamp; huge: the far clamp.
  EXPECT_EQ(StereoBaseDistance(MakeBoxMesh({0.02, 0.02, 0.02}), c, p), p.min_base_distance_m);
  EXPECT_EQ(StereoBaseDistance(MakeBoxMesh({0.5, 0.5, 1.5}), c, p), p.max_base_distance_m);
}

TEST_F(StereoScenesTest, ElevenObjectsAllSeenWholeAtTheBaseStep) {
  for (StereoSplit split : {StereoSplit::kDevelopment, StereoSplit::kTest}) {
    SCOPED_TRACE(StereoSplitName(split));
    const std::vector<StereoObject>& objects = StereoObjects(split);
    ASSERT_EQ(objects.size(), 11u);
    std::set<std::string> names, classes;
    const StereoRenderer renderer = QuarterRenderer();
    for (const StereoObject& o : objects) {
      names.insert(o.name);
      ASSERT_GE(o.colours.size(), 1u);
      ASSERT_LE(o.colours.size(), 2u);
      const StereoSample s = Sample(o.name, StereoCondition::kBase, 0, 1, renderer, split);
      classes.insert(s.class_name);
      SCOPED_TRACE(o.name);
      EXPECT_GT(s.target_pixels, 300);
      EXPECT_FALSE(s.target_clipped);
      EXPECT_GT(cv::countNonZero(s.frame.right_mask), 300);
      EXPECT_GT(s.true_scale_m, 0.05);
      EXPECT_LT(s.true_scale_m, 3.0);
      EXPECT_LE(s.distance_m, 3.0);
      // The truth is the placed mesh's: its box diagonal bounds it from above.
      const MeshModel* model = catalog_->Find(o.model_id);
      ASSERT_NE(model, nullptr);
      Result<std::shared_ptr<const TriangleMesh>> mesh = catalog_->Mesh(*model);
      ASSERT_TRUE(mesh.ok());
      EXPECT_LE(s.true_scale_m, (*mesh)->Bounds().sizes().norm() + 1e-9);
      EXPECT_DOUBLE_EQ(s.true_scale_m, MaxVertexDistance(**mesh));
    }
    EXPECT_EQ(names.size(), 11u);
    EXPECT_EQ(classes.size(), 11u);  // the catalogue's ten classes and the robot
  }
  // The test split's objects are other meshes than development's (but the one robot).
  for (size_t i = 0; i < 10; ++i) {
    EXPECT_NE(StereoObjects(StereoSplit::kTest)[i].model_id,
              StereoObjects(StereoSplit::kDevelopment)[i].model_id);
  }
}

TEST_F(StereoScenesTest, RoomWithoutItsObjectHasEmptyMasks) {
  const StereoRenderer renderer = QuarterRenderer();
  StereoSceneParams p;
  p.omit_object = true;
  const StereoSample empty =
      Sample("cup", StereoCondition::kOcclusion, 5, 3, renderer, StereoSplit::kDevelopment, p);
  const StereoSample full = Sample("cup", StereoCondition::kOcclusion, 5, 3, renderer);
  EXPECT_EQ(empty.target_pixels, 0);
  EXPECT_EQ(cv::countNonZero(empty.frame.right_mask), 0);
  EXPECT_GT(full.target_pixels, 300);
  EXPECT_EQ(empty.occlusion_fraction, 0.0);
  // The same room: the images differ where the object (and its occluder) stood.
  cv::Mat diff;
  cv::absdiff(empty.frame.left, full.frame.left, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::countNonZero(diff > 40), 2 * full.target_pixels + 20000);
}

TEST_F(StereoScenesTest, WallsAndFloorsAreTextured) {
  const StereoRenderer renderer = QuarterRenderer();
  const StereoSample s = Sample("cup", StereoCondition::kBase, 0, 1, renderer);
  // The noise texture's spread over the wall's pixels exceeds the sensor noise (2).
  cv::Mat grey;
  cv::cvtColor(s.frame.left, grey, cv::COLOR_BGR2GRAY);
  cv::Mat row = grey(cv::Rect(0, 0, grey.cols, 4));
  cv::Scalar mean, sd;
  cv::meanStdDev(row, mean, sd);
  EXPECT_GT(sd[0], 2.5);
}

TEST_F(StereoScenesTest, SeedReproducesTheImages) {
  const StereoRenderer renderer = QuarterRenderer();
  const StereoSample a = Sample("lamp", StereoCondition::kYaw, 3, 11, renderer);
  const StereoSample b = Sample("lamp", StereoCondition::kYaw, 3, 11, renderer);
  const StereoSample c = Sample("lamp", StereoCondition::kYaw, 3, 12, renderer);
  ASSERT_FALSE(a.frame.left.empty());
  EXPECT_EQ(cv::norm(a.frame.left, b.frame.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.frame.right, b.frame.right, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.frame.left_mask, b.frame.left_mask, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.frame.left, c.frame.left, cv::NORM_L1), 0.0);
}

TEST_F(StereoScenesTest, OcclusionIsMeasuredWithinTheAskedShare) {
  const StereoRenderer renderer = QuarterRenderer();
  const StereoSample clear = Sample("chair", StereoCondition::kBase, 0, 4, renderer);
  for (int step : {0, 4, 9}) {
    const StereoSample s = Sample("chair", StereoCondition::kOcclusion, step, 4, renderer);
    SCOPED_TRACE(step);
    EXPECT_GE(s.occlusion_fraction, 0.0);
    EXPECT_LE(s.occlusion_fraction, 0.2 + 1e-9);
    EXPECT_NEAR(s.occlusion_fraction, s.conditions.occlusion_fraction, 0.01);
    // Measured against the same view without the occluder.
    EXPECT_NEAR(s.target_pixels, clear.target_pixels * (1.0 - s.occlusion_fraction), 1.0);
  }
  EXPECT_EQ(clear.occlusion_fraction, 0.0);
}

TEST_F(StereoScenesTest, ScaleMovesTheRigAndGrowsTheObject) {
  const StereoRenderer renderer = QuarterRenderer();
  const StereoSample small = Sample("bottle", StereoCondition::kScale, 0, 2, renderer);
  const StereoSample large = Sample("bottle", StereoCondition::kScale, 9, 2, renderer);
  EXPECT_NEAR(small.distance_m, 2.0 * small.base_distance_m, 1e-9);
  EXPECT_NEAR(large.distance_m, 0.5 * large.base_distance_m, 1e-9);
  EXPECT_FALSE(large.target_clipped);
  // Height in pixels 4x the far one, and a little more: the silhouette's top and bottom
  // lie on the bottle's near side, which is relatively nearer to the nearer rig (~4.3
  // for its 4 cm radius at 0.36 and 1.46 m).
  const double ratio = static_cast<double>(cv::boundingRect(large.frame.left_mask).height) /
                       cv::boundingRect(small.frame.left_mask).height;
  EXPECT_GT(ratio, 3.9);
  EXPECT_LT(ratio, 4.6);
}

TEST_F(StereoScenesTest, HalfTurnOfRollTurnsTheImageAboutThePrincipalPoint) {
  // Turned by 180 deg about its centre, the rig's left camera stands where the right
  // one stood, upside down: its mask is the unrolled right mask turned by 180 deg.
  StereoRenderer::Params p;
  p.width = 320;
  p.height = 240;
  p.focal_px = 262.5;
  const StereoRenderer renderer(p);
  const StereoSample level = Sample("cup", StereoCondition::kBase, 0, 5, renderer);
  const StereoSample turned = Sample("cup", StereoCondition::kRoll, 0, 5, renderer);  // -180
  cv::Mat expected;
  cv::flip(level.frame.right_mask, expected, -1);
  cv::Mat differ;
  cv::compare(expected, turned.frame.left_mask, differ, cv::CMP_NE);
  EXPECT_LE(cv::countNonZero(differ), 0.01 * turned.target_pixels);
  EXPECT_GT(turned.target_pixels, 100);
}

TEST_F(StereoScenesTest, EveryRollAndYawStepSeesTheSmallestObjectWhole) {
  // The cup's middle is 5 cm up: the rig stands higher, or a rig rolled by 90 deg would
  // put a camera under the floor.
  const StereoRenderer renderer = QuarterRenderer();
  for (StereoCondition c : {StereoCondition::kRoll, StereoCondition::kYaw}) {
    for (int step = 0; step < kStereoConditionSteps; ++step) {
      const StereoSample s = Sample("cup", c, step, 6, renderer);
      SCOPED_TRACE(StereoConditionName(c) + " " + std::to_string(step));
      EXPECT_GT(s.target_pixels, 200);
      EXPECT_GT(cv::countNonZero(s.frame.right_mask), 200);
      EXPECT_FALSE(s.target_clipped);
    }
  }
}

TEST_F(StereoScenesTest, DistractorsNeverHideTheObject) {
  // With the clutter or without it (no distractors, no rectangles), the object's mask is
  // the same, for several seeds and the nearest rig (scale 2x).
  const StereoRenderer renderer = QuarterRenderer();
  StereoSceneParams bare;
  bare.min_distractors = bare.max_distractors = 0;
  bare.max_wall_rectangles = 0;
  for (uint64_t seed : {1, 2, 3}) {
    for (const char* name : {"cup", "table"}) {
      const StereoObject* o = FindStereoObject(name);
      const StereoConditions near = *StereoConditions::Step(StereoCondition::kScale, 9);
      Result<StereoSample> busy = MakeStereoSample(*o, near, *catalog_, renderer, seed);
      Result<StereoSample> empty = MakeStereoSample(*o, near, *catalog_, renderer, seed, bare);
      ASSERT_TRUE(busy.ok() && empty.ok());
      EXPECT_GT(busy->scene.geometry->num_objects(), empty->scene.geometry->num_objects());
      EXPECT_EQ(cv::norm(busy->frame.left_mask, empty->frame.left_mask, cv::NORM_L1), 0.0)
          << name << " seed " << seed;
    }
  }
}

// The close condition brings the rig to 2x-4x the base distance, but no nearer than a
// disparity of half the image width at the object's base centre.
TEST_F(StereoScenesTest, CloseStepsStopAtHalfTheImageWidthOfDisparity) {
  const StereoRenderer renderer = QuarterRenderer();
  const StereoCalibration c = renderer.calibration();
  const double nearest = c.fx * c.baseline_m / (0.5 * c.width);
  const StereoSample first = Sample("cup", StereoCondition::kClose, 0, 1, renderer);
  const StereoSample last = Sample("cup", StereoCondition::kClose, 9, 1, renderer);
  EXPECT_NEAR(first.distance_m, first.base_distance_m / 2, 1e-9);
  EXPECT_GT(first.distance_m, nearest);
  EXPECT_NEAR(last.distance_m, nearest, 1e-9);  // 4x would be nearer
  EXPECT_GT(cv::countNonZero(last.frame.left_mask), 0);
  EXPECT_GT(cv::countNonZero(last.frame.right_mask), 0);
}

TEST_F(StereoScenesTest, UnknownModelIsAnError) {
  StereoObject o = *FindStereoObject("cup");
  o.model_id = "cup/none.obj";
  EXPECT_EQ(
      MakeStereoSample(o, StereoConditions{}, *catalog_, QuarterRenderer(), 1).status().code(),
      StatusCode::kInvalidArgument);
  o = *FindStereoObject("cup");
  o.colours.clear();
  EXPECT_EQ(
      MakeStereoSample(o, StereoConditions{}, *catalog_, QuarterRenderer(), 1).status().code(),
      StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette::sim
