#include "silhouette/core/status.h"

#include <gtest/gtest.h>

#include "silhouette/core/result.h"

namespace silhouette {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return Status::InvalidArgument("x: must be even, got " + std::to_string(x));
  return x / 2;
}

Result<int> Quarter(int x) {
  SILHOUETTE_ASSIGN_OR_RETURN(int h, Half(x));
  return Half(h);
}

TEST(StatusTest, OkByDefaultAndNamesCode) {
  EXPECT_TRUE(Status().ok());
  Status s = Status::NotFound("class 'chair'");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.ToString(), "NOT_FOUND: class 'chair'");
  EXPECT_EQ(s.WithPrefix("GetClass").message(), "GetClass: class 'chair'");
}

TEST(ResultTest, PropagatesErrors) {
  EXPECT_EQ(*Quarter(8), 2);
  Result<int> bad = Quarter(6);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "x: must be even, got 3");
}

}  // namespace
}  // namespace silhouette
