// The stereo half of the service core (server/core/stereo_service.h) through ServiceCore, on
// drawn pairs (tests/testing/stereo_fixtures.h) and a SQLite store.
#include "server/core/stereo_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "model_store/sqlite/sqlite_store.h"
#include "server/core/service_core.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::DrawnStereoScene;
using testing::DrawStereoScene;
using testing::kDrawnBlue;
using testing::kDrawnRed;
using testing::SquareOutline;

std::unique_ptr<ServiceCore> CoreOn(const std::string& path) {
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  auto core = std::make_unique<ServiceCore>(std::move(store).value(), ServiceCore::Params{});
  const Status loaded = core->LoadModels();
  EXPECT_TRUE(loaded.ok()) << loaded.ToString();
  return core;
}

StereoService::TrainingPair Masked(const DrawnStereoScene& s) { return {s.pair, s.mask, {}}; }

// A small red square near the rig, a large one farther away: one colour and shape,
// told apart by their 3D scale (0.21 m and 0.57 m corner to corner).
const DrawnStereoScene& Small() {
  static const DrawnStereoScene s = DrawStereoScene(SquareOutline(0.15), 0.8, kDrawnRed, 4);
  return s;
}
const DrawnStereoScene& Large() {
  static const DrawnStereoScene s = DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnRed, 5);
  return s;
}

int64_t Create(ServiceCore& core, const std::string& name) {
  Result<ClassInfo> info = core.CreateClass(name, "");
  EXPECT_TRUE(info.ok()) << info.status().ToString();
  return info.ok() ? info->id : -1;
}

TEST(StereoServiceTest, AddThenRecogniseWithBothRules) {
  auto core = CoreOn(":memory:");
  const int64_t small_id = Create(*core, "small");
  const int64_t large_id = Create(*core, "large");
  Result<StereoService::AddSummary> added = core->stereo().AddExamples("small", {Masked(Small())});
  ASSERT_TRUE(added.ok()) << added.status().ToString();
  ASSERT_EQ(added->example_ids.size(), 1u);
  EXPECT_NEAR(added->examples[0].scale_m, Small().true_scale, 0.03 * Small().true_scale);
  EXPECT_DOUBLE_EQ(added->class_scale_m, added->examples[0].scale_m);

  // The large class from two pairs, one marked by a box (the square fills its box).
  const DrawnStereoScene nearer = DrawStereoScene(SquareOutline(0.4), 1.4, kDrawnRed, 7);
  StereoService::TrainingPair boxed{nearer.pair, {}, cv::boundingRect(nearer.mask)};
  added = core->stereo().AddExamples("large", {Masked(Large()), boxed});
  ASSERT_TRUE(added.ok()) << added.status().ToString();
  ASSERT_EQ(added->example_ids.size(), 2u);
  EXPECT_NEAR(added->class_scale_m, Large().true_scale, 0.03 * Large().true_scale);

  Result<ClassInfo> info = core->GetClass("large");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_stereo_examples, 2);
  EXPECT_EQ(info->num_examples, 0);  // no range examples
  ASSERT_NE(core->stereo().Model(large_id), nullptr);
  ASSERT_NE(core->stereo().Model(small_id), nullptr);
  EXPECT_DOUBLE_EQ(core->stereo().Model(large_id)->train_scale_m, added->class_scale_m);

  const DrawnStereoScene test = DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnRed, 6, 0.8);
  for (std::optional<StereoRule> rule :
       {std::optional<StereoRule>(), std::optional(StereoRule::kThesis),
        std::optional(StereoRule::kFused)}) {
    Result<StereoService::Recognition> r = core->stereo().Recognize(test.pair, {}, rule);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->rule, rule.value_or(StereoRule::kFused));
    ASSERT_EQ(r->result.candidates.size(), 2u);
    ASSERT_EQ(r->result.answer, 0);
    EXPECT_EQ(r->models[r->result.candidates[0].model].class_name, "large");
    EXPECT_GT(r->result.candidates[0].score, r->result.candidates[1].score);
    EXPECT_GT(r->result.candidates[1].error_p, 30);
  }
  // Only the named class is tried: the small one does not fit the thesis's rule (the
  // fused rule's colour and shape agreement alone pass its min_score).
  Result<StereoService::Recognition> r =
      core->stereo().Recognize(test.pair, {"small"}, StereoRule::kThesis);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->result.candidates.size(), 1u);
  EXPECT_EQ(r->models[0].class_name, "small");
  EXPECT_EQ(r->result.answer, -1);
  EXPECT_GT(r->result.candidates[0].error_p, 30);
}

TEST(StereoServiceTest, OneBadPairStoresNothing) {
  auto core = CoreOn(":memory:");
  const int64_t id = Create(*core, "large");
  const DrawnStereoScene unrectified =
      DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnRed, 5, 1.0, /*right_row_shift=*/40);
  Result<StereoService::AddSummary> added =
      core->stereo().AddExamples("large", {Masked(Large()), Masked(unrectified)});
  ASSERT_EQ(added.status().code(), StatusCode::kInvalidArgument) << added.status().ToString();
  EXPECT_EQ(added.status().message().rfind("examples[1]: ", 0), 0u) << added.status().message();

  StereoService::TrainingPair outside{Large().pair, {}, cv::Rect(600, 400, 100, 100)};
  added = core->stereo().AddExamples("large", {outside, Masked(Large())});
  ASSERT_EQ(added.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(added.status().message().find("examples[0]: bbox: leaves"), std::string::npos)
      << added.status().message();

  EXPECT_EQ(core->GetClass("large")->num_stereo_examples, 0);
  EXPECT_EQ(core->stereo().Model(id), nullptr);
  EXPECT_EQ(core->stereo().Recognize(Large().pair, {}, {}).status().code(),
            StatusCode::kFailedPrecondition);

  // The good pair alone is taken.
  ASSERT_TRUE(core->stereo().AddExamples("large", {Masked(Large())}).ok());
  EXPECT_EQ(core->GetClass("large")->num_stereo_examples, 1);
}

TEST(StereoServiceTest, UnknownClassesMissingModelsAndAbsentColours) {
  auto core = CoreOn(":memory:");
  EXPECT_EQ(core->stereo().AddExamples("nope", {Masked(Large())}).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(core->stereo().AddExamples("nope", {}).status().code(), StatusCode::kInvalidArgument);
  Result<StereoService::Recognition> r = core->stereo().Recognize(Large().pair, {}, {});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
  EXPECT_NE(r.status().message().find("no class has stereo examples"), std::string::npos);

  Create(*core, "large");
  Create(*core, "range_only");
  ASSERT_TRUE(core->stereo().AddExamples("large", {Masked(Large())}).ok());
  EXPECT_EQ(core->stereo().Recognize(Large().pair, {"nope"}, {}).status().code(),
            StatusCode::kNotFound);
  r = core->stereo().Recognize(Large().pair, {"large", "range_only"}, {});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("'range_only' has no stereo examples"), std::string::npos)
      << r.status().message();

  const DrawnStereoScene blue = DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnBlue, 5);
  const Result<StereoService::Recognition> none = core->stereo().Recognize(blue.pair, {}, {});
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_EQ(none->result.answer, -1);
  const DrawnStereoScene unrectified =
      DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnRed, 5, 1.0, /*right_row_shift=*/40);
  EXPECT_EQ(core->stereo().Recognize(unrectified.pair, {}, {}).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST(StereoServiceTest, DeletingAClassDropsItsStereoModel) {
  auto core = CoreOn(":memory:");
  const int64_t id = Create(*core, "large");
  ASSERT_TRUE(core->stereo().AddExamples("large", {Masked(Large())}).ok());
  ASSERT_NE(core->stereo().Model(id), nullptr);
  ASSERT_TRUE(core->DeleteClass("large").ok());
  EXPECT_EQ(core->stereo().Model(id), nullptr);
  EXPECT_EQ(core->stereo().Recognize(Large().pair, {}, {}).status().code(),
            StatusCode::kFailedPrecondition);
  // A class of the same name starts without the old pairs (the store cascades).
  const int64_t again = Create(*core, "large");
  EXPECT_EQ(core->GetClass("large")->num_stereo_examples, 0);
  EXPECT_EQ(core->stereo().Model(again), nullptr);
  ASSERT_TRUE(core->stereo().Load().ok());
  EXPECT_EQ(core->stereo().Model(again), nullptr);
}

TEST(StereoServiceTest, RestartKeepsTheStereoClass) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("silhouette_stereo_service_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "store.db").string();
  double trained_scale = 0;
  int64_t id = 0;
  {
    auto core = CoreOn(path);
    id = Create(*core, "large");
    Create(*core, "small");
    ASSERT_TRUE(core->stereo().AddExamples("small", {Masked(Small())}).ok());
    Result<StereoService::AddSummary> added =
        core->stereo().AddExamples("large", {Masked(Large())});
    ASSERT_TRUE(added.ok()) << added.status().ToString();
    trained_scale = added->class_scale_m;
  }
  {
    auto core = CoreOn(path);
    ASSERT_NE(core->stereo().Model(id), nullptr);
    EXPECT_DOUBLE_EQ(core->stereo().Model(id)->train_scale_m, trained_scale);
    EXPECT_EQ(core->GetClass("large")->num_stereo_examples, 1);
    const DrawnStereoScene test = DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnRed, 6);
    Result<StereoService::Recognition> r = core->stereo().Recognize(test.pair, {}, {});
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->result.answer, 0);
    EXPECT_EQ(r->models[r->result.candidates[0].model].class_name, "large");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace silhouette
