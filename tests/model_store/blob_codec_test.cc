#include "model_store/blob_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace silhouette::internal {
namespace {

const BlobLocation kWhere{"models", "7", "feature_mean"};

std::vector<uint8_t> Bytes(std::initializer_list<int> b) {
  return std::vector<uint8_t>(b.begin(), b.end());
}

TEST(BlobCodecTest, DoublesAreLittleEndianBinary64) {
  struct Case {
    double value;
    std::vector<uint8_t> bytes;
  };
  const std::vector<Case> cases = {
      {1.0, Bytes({0, 0, 0, 0, 0, 0, 0xF0, 0x3F})},
      {-2.0, Bytes({0, 0, 0, 0, 0, 0, 0x00, 0xC0})},
      {0.5, Bytes({0, 0, 0, 0, 0, 0, 0xE0, 0x3F})},
      {0.0, Bytes({0, 0, 0, 0, 0, 0, 0, 0})},
  };
  for (const Case& c : cases) {
    Eigen::VectorXd v(1);
    v << c.value;
    EXPECT_EQ(EncodeVector(v), c.bytes) << c.value;
    Result<Eigen::VectorXd> back = DecodeVector(c.bytes, 1, kWhere);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ((*back)(0), c.value);
  }
}

TEST(BlobCodecTest, MatrixIsColumnMajor) {
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  const std::vector<uint8_t> bytes = EncodeMatrix(m);
  ASSERT_EQ(bytes.size(), 6u * 8u);
  // Second stored value is m(1, 0) = 4.
  Result<Eigen::VectorXd> flat = DecodeVector(bytes, 6, kWhere);
  ASSERT_TRUE(flat.ok());
  EXPECT_EQ((*flat)(1), 4.0);
  EXPECT_EQ((*flat)(2), 2.0);
  Result<Eigen::MatrixXd> back = DecodeMatrix(bytes, 2, 3, kWhere);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == m);
}

TEST(BlobCodecTest, PointsAreInt32Pairs) {
  const std::vector<cv::Point> points = {
      {1, -1}, {std::numeric_limits<int>::max(), 0}, {std::numeric_limits<int>::min(), 300}};
  const std::vector<uint8_t> bytes = EncodePoints(points);
  ASSERT_EQ(bytes.size(), 24u);
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 8),
            Bytes({1, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF}));
  Result<std::vector<cv::Point>> back = DecodePoints(bytes, kWhere);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, points);
}

TEST(BlobCodecTest, EmptyRoundTrips) {
  Result<Eigen::VectorXd> v = DecodeVector(EncodeVector(Eigen::VectorXd()), 0, kWhere);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->size(), 0);
  Result<std::vector<cv::Point>> p = DecodePoints({}, kWhere);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->empty());
}

TEST(BlobCodecTest, WrongLengthIsDataLossNamingTheColumn) {
  const std::vector<uint8_t> twelve(12, 0);
  struct Case {
    const char* what;
    Status status;
  };
  const std::vector<Case> cases = {
      {"vector, any size", DecodeVector(twelve, -1, kWhere).status()},
      {"vector, expected 2", DecodeVector(std::vector<uint8_t>(8, 0), 2, kWhere).status()},
      {"matrix", DecodeMatrix(twelve, 1, 2, kWhere).status()},
      {"matrix, negative rows", DecodeMatrix(twelve, -1, 2, kWhere).status()},
      {"matrix, huge", DecodeMatrix(twelve, int64_t{1} << 40, int64_t{1} << 40, kWhere).status()},
      {"points", DecodePoints(twelve, kWhere).status()},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.status.code(), StatusCode::kDataLoss) << c.what;
    EXPECT_NE(c.status.message().find("models row 7 column feature_mean"), std::string::npos)
        << c.what << ": " << c.status.message();
  }
}

TEST(BlobCodecTest, NonFiniteValuesAreDataLoss) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd v(3);
    v << 1, bad, 2;
    Result<Eigen::VectorXd> back = DecodeVector(EncodeVector(v), 3, kWhere);
    ASSERT_FALSE(back.ok());
    EXPECT_EQ(back.status().code(), StatusCode::kDataLoss);
    EXPECT_NE(back.status().message().find("value 1"), std::string::npos);
  }
}

}  // namespace
}  // namespace silhouette::internal
