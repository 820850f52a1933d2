// The byte layout of the model store's BLOB columns. It is disk format, fixed so that a
// store file moves between machines: float64 values as IEEE-754 binary64, little-endian;
// matrices column-major (Eigen's order); contour points as (x, y) pairs of int32,
// little-endian. Decoding checks the length and that every value is finite, and names
// the table, row and column on failure (DataLoss), so a corrupt row never crashes.
// Pure functions: thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette::internal {

// Where a blob came from, for error messages: "<table> row <row> column <column>".
struct BlobLocation {
  const char* table = "";
  std::string row;  // the row's key as text ("12", or "contour 5, descriptor 1")
  const char* column = "";
  std::string ToString() const;
};

std::vector<uint8_t> EncodeVector(const Eigen::VectorXd& v);
std::vector<uint8_t> EncodeMatrix(const Eigen::MatrixXd& m);  // column-major
std::vector<uint8_t> EncodePoints(const std::vector<cv::Point>& points);

// `expected_size` < 0 accepts any whole number of float64 values.
Result<Eigen::VectorXd> DecodeVector(std::span<const uint8_t> bytes, int64_t expected_size,
                                     const BlobLocation& where);
// Requires rows, cols >= 0; DataLoss unless bytes hold exactly rows * cols values.
Result<Eigen::MatrixXd> DecodeMatrix(std::span<const uint8_t> bytes, int64_t rows, int64_t cols,
                                     const BlobLocation& where);
Result<std::vector<cv::Point>> DecodePoints(std::span<const uint8_t> bytes,
                                            const BlobLocation& where);

// A stereo example's colour regions: per region R, G, B, area fraction and palette index
// as float64 (both stores' stereo_examples.colours). DataLoss unless the blob holds one
// or two regions.
std::vector<uint8_t> EncodeColours(const ColourDescriptor& colour);
Result<ColourDescriptor> DecodeColours(std::span<const uint8_t> bytes, const BlobLocation& where);

}  // namespace silhouette::internal
