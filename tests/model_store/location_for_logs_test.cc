#include <gtest/gtest.h>

#include <string>

#include "model_store/model_store.h"

namespace silhouette {
namespace {

TEST(LocationForLogsTest, HidesEveryFormOfPostgresPassword) {
  EXPECT_EQ(LocationForLogs("postgresql://robot:s3cret@db:5432/models"),
            "postgresql://robot:***@db:5432/models");
  EXPECT_EQ(LocationForLogs("postgres://robot:s3cret@db/models?sslmode=require"),
            "postgres://robot:***@db/models?sslmode=require");
  EXPECT_EQ(LocationForLogs("postgresql://robot@db/models?password=s3cret&sslmode=require"),
            "postgresql://robot@db/models?password=***&sslmode=require");
  EXPECT_EQ(LocationForLogs("postgresql://db/models?sslmode=require&password=s3cret"),
            "postgresql://db/models?sslmode=require&password=***");
  EXPECT_EQ(LocationForLogs("postgresql://a:b@db/m?password=c&password=d"),
            "postgresql://a:***@db/m?password=***&password=***");
}

TEST(LocationForLogsTest, LeavesWhatHoldsNoPasswordAsItIs) {
  EXPECT_EQ(LocationForLogs("postgresql://robot@db:5432/models"),
            "postgresql://robot@db:5432/models");
  // An '@' after the authority (in the database name or the query) is not a password's end.
  EXPECT_EQ(LocationForLogs("postgresql://db:5432/a@b"), "postgresql://db:5432/a@b");
  EXPECT_EQ(LocationForLogs("postgresql://db/m?application_name=x@y"),
            "postgresql://db/m?application_name=x@y");
  EXPECT_EQ(LocationForLogs("postgresql://db/m?passwordless=1"),
            "postgresql://db/m?passwordless=1");
  EXPECT_EQ(LocationForLogs("data/silhouette.db"), "data/silhouette.db");
  EXPECT_EQ(LocationForLogs("/tmp/user:pass@x.db"), "/tmp/user:pass@x.db");
}

}  // namespace
}  // namespace silhouette
