#include "model_store/blob_codec.h"

#include <bit>
#include <cmath>
#include <limits>

namespace silhouette::internal {
namespace {

static_assert(std::numeric_limits<double>::is_iec559, "the store writes IEEE-754 binary64");
static_assert(sizeof(int) == 4, "contour points are stored as int32");

constexpr int64_t kDoubleBytes = 8;
constexpr int64_t kPointBytes = 8;  // two int32

// Byte by byte rather than memcpy so the layout does not depend on the host's order.
void PutU64(uint64_t v, std::vector<uint8_t>* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void PutU32(uint32_t v, std::vector<uint8_t>* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

uint64_t GetU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

uint32_t GetU32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}

std::vector<uint8_t> EncodeDoubles(const double* values, int64_t n) {
  std::vector<uint8_t> out;
  out.reserve(static_cast<size_t>(n * kDoubleBytes));
  for (int64_t i = 0; i < n; ++i) PutU64(std::bit_cast<uint64_t>(values[i]), &out);
  return out;
}

// Fills `out[0..n)`; DataLoss at the first non-finite value.
Status DecodeDoubles(const uint8_t* bytes, int64_t n, double* out, const BlobLocation& where) {
  for (int64_t i = 0; i < n; ++i) {
    out[i] = std::bit_cast<double>(GetU64(bytes + i * kDoubleBytes));
    if (!std::isfinite(out[i])) {
      return Status::DataLoss(where.ToString() + ": value " + std::to_string(i) + " is not finite");
    }
  }
  return Status::Ok();
}

Status WrongLength(const BlobLocation& where, size_t bytes, const std::string& expected) {
  return Status::DataLoss(where.ToString() + ": blob of " + std::to_string(bytes) +
                          " bytes, expected " + expected);
}

}  // namespace

std::string BlobLocation::ToString() const {
  return std::string(table) + " row " + row + " column " + column;
}

std::vector<uint8_t> EncodeVector(const Eigen::VectorXd& v) {
  return EncodeDoubles(v.data(), v.size());
}

std::vector<uint8_t> EncodeMatrix(const Eigen::MatrixXd& m) {
  // Eigen's default storage is column-major, which is the stored order.
  return EncodeDoubles(m.data(), m.size());
}

std::vector<uint8_t> EncodePoints(const std::vector<cv::Point>& points) {
  std::vector<uint8_t> out;
  out.reserve(points.size() * kPointBytes);
  for (const cv::Point& p : points) {
    PutU32(static_cast<uint32_t>(p.x), &out);
    PutU32(static_cast<uint32_t>(p.y), &out);
  }
  return out;
}

Result<Eigen::VectorXd> DecodeVector(std::span<const uint8_t> bytes, int64_t expected_size,
                                     const BlobLocation& where) {
  const int64_t size = static_cast<int64_t>(bytes.size());
  if (expected_size >= 0 && size != expected_size * kDoubleBytes) {
    return WrongLength(where, bytes.size(), std::to_string(expected_size) + " float64 values");
  }
  if (size % kDoubleBytes != 0) {
    return WrongLength(where, bytes.size(), "a multiple of 8 (float64 values)");
  }
  Eigen::VectorXd v(size / kDoubleBytes);
  SILHOUETTE_RETURN_IF_ERROR(DecodeDoubles(bytes.data(), v.size(), v.data(), where));
  return v;
}

Result<Eigen::MatrixXd> DecodeMatrix(std::span<const uint8_t> bytes, int64_t rows, int64_t cols,
                                     const BlobLocation& where) {
  // Bound the sizes before multiplying so a corrupt header cannot overflow.
  constexpr int64_t kMaxSide = int64_t{1} << 24;
  if (rows < 0 || cols < 0 || rows > kMaxSide || cols > kMaxSide) {
    return Status::DataLoss(where.ToString() + ": implausible size " + std::to_string(rows) +
                            " x " + std::to_string(cols));
  }
  if (static_cast<int64_t>(bytes.size()) != rows * cols * kDoubleBytes) {
    return WrongLength(where, bytes.size(),
                       std::to_string(rows) + " x " + std::to_string(cols) + " float64 values");
  }
  Eigen::MatrixXd m(rows, cols);
  SILHOUETTE_RETURN_IF_ERROR(DecodeDoubles(bytes.data(), m.size(), m.data(), where));
  return m;
}

Result<std::vector<cv::Point>> DecodePoints(std::span<const uint8_t> bytes,
                                            const BlobLocation& where) {
  if (bytes.size() % kPointBytes != 0) {
    return WrongLength(where, bytes.size(), "a multiple of 8 (int32 x, y pairs)");
  }
  std::vector<cv::Point> points(bytes.size() / kPointBytes);
  for (size_t i = 0; i < points.size(); ++i) {
    const uint8_t* p = bytes.data() + i * kPointBytes;
    points[i].x = static_cast<int32_t>(GetU32(p));
    points[i].y = static_cast<int32_t>(GetU32(p + 4));
  }
  return points;
}

namespace {
constexpr int kColourFields = 5;  // R, G, B, area fraction, palette index
}  // namespace

std::vector<uint8_t> EncodeColours(const ColourDescriptor& colour) {
  Eigen::VectorXd v(kColourFields * static_cast<Eigen::Index>(colour.regions.size()));
  for (size_t r = 0; r < colour.regions.size(); ++r) {
    const ColourDescriptor::Region& region = colour.regions[r];
    v.segment<kColourFields>(kColourFields * r) << region.mean(0), region.mean(1), region.mean(2),
        region.area_fraction, region.palette_index;
  }
  return EncodeVector(v);
}

Result<ColourDescriptor> DecodeColours(std::span<const uint8_t> bytes, const BlobLocation& where) {
  const int64_t values = static_cast<int64_t>(bytes.size() / sizeof(double));
  if (values != kColourFields && values != 2 * kColourFields) {
    return Status::DataLoss(where.ToString() + ": " + std::to_string(bytes.size()) +
                            " bytes, not 1 or 2 regions");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const Eigen::VectorXd v, DecodeVector(bytes, values, where));
  ColourDescriptor colour;
  for (int64_t r = 0; r < values / kColourFields; ++r) {
    ColourDescriptor::Region region;
    region.mean = v.segment<3>(kColourFields * r);
    region.area_fraction = v(kColourFields * r + 3);
    region.palette_index = static_cast<int>(v(kColourFields * r + 4));
    colour.regions.push_back(region);
  }
  return colour;
}

}  // namespace silhouette::internal
