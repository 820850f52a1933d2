#include "silhouette/core/stage_timer.h"

#include <gtest/gtest.h>

namespace silhouette {
namespace {

TEST(StageTimesTest, AccumulatesByNameInOrder) {
  StageTimes t;
  t.Add("rendering", 1.5);
  t.Add("contours", 2.0);
  t.Add("rendering", 0.5);
  ASSERT_EQ(t.ms.size(), 2u);
  EXPECT_EQ(t.ms[0].first, "rendering");
  EXPECT_DOUBLE_EQ(t.Get("rendering"), 2.0);
  EXPECT_DOUBLE_EQ(t.Get("absent"), 0.0);
  EXPECT_DOUBLE_EQ(t.Total(), 4.0);
}

TEST(ScopedStageTimerTest, RecordsOnceAndToleratesNull) {
  StageTimes t;
  {
    ScopedStageTimer timer(&t, "x");
    timer.Stop();
  }
  ASSERT_EQ(t.ms.size(), 1u);
  EXPECT_GE(t.Get("x"), 0.0);
  ScopedStageTimer none(nullptr, "y");  // must not crash
}

}  // namespace
}  // namespace silhouette
