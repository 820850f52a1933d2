// KITTI Velodyne ".bin": packed little-endian float32 x y z reflectance, metres, REP-103;
// SemanticKITTI ".label": packed little-endian uint32, one per point of the .bin;
// ".ring": one uint8 beam id per point of the .bin.
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette {

Result<std::vector<Eigen::Vector3f>> ReadKittiBinPoints(const std::string& path) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(path));
  return ParseKittiBinPoints(data, path);
}

Result<std::vector<Eigen::Vector3f>> ParseKittiBinPoints(std::string_view data,
                                                         const std::string& path) {
  constexpr int64_t kRecordBytes = 16;  // x y z reflectance, float32 each
  const int64_t size = static_cast<int64_t>(data.size());
  if (size % kRecordBytes != 0) {
    return internal::ByteError(path, size - size % kRecordBytes,
                               "truncated point record: file size " + std::to_string(size) +
                                   " is not a multiple of 16 bytes (float32 x y z reflectance)");
  }
  if (size == 0) return Status::InvalidArgument(path + ": no points (empty file)");
  const int64_t n = size / kRecordBytes;
  std::vector<Eigen::Vector3f> points(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const char* rec = data.data() + i * kRecordBytes;
    points[i] = Eigen::Vector3f(internal::LoadLE<float>(rec), internal::LoadLE<float>(rec + 4),
                                internal::LoadLE<float>(rec + 8));
  }
  return points;
}

std::string KittiRingPath(const std::string& bin_path) {
  return std::filesystem::path(bin_path).replace_extension(".ring").string();
}

Result<std::vector<int>> ReadKittiRings(const std::string& ring_path) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(ring_path));
  return std::vector<int>(reinterpret_cast<const uint8_t*>(data.data()),
                          reinterpret_cast<const uint8_t*>(data.data()) + data.size());
}

Result<Scan> ReadKittiBin(const std::string& path, std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(path));
  const std::string ring_path = KittiRingPath(path);
  std::error_code ec;
  if (!std::filesystem::exists(ring_path, ec)) return ParseKittiBin(data, path, cell_of_file_point);
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector3f> points,
                              ParseKittiBinPoints(data, path));
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<int> rings, ReadKittiRings(ring_path));
  if (rings.size() != points.size()) {
    return Status::InvalidArgument(ring_path + ": " + std::to_string(rings.size()) +
                                   " beam ids (one byte each) for the " +
                                   std::to_string(points.size()) + " points of " + path);
  }
  return internal::OrganizeList(points, &rings, path, cell_of_file_point);
}

Result<Scan> ParseKittiBin(std::string_view data, const std::string& path,
                           std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector3f> points,
                              ParseKittiBinPoints(data, path));
  return internal::OrganizeList(points, nullptr, path, cell_of_file_point);
}

Result<std::vector<uint32_t>> ReadSemanticKittiLabels(const std::string& path) {
  constexpr int64_t kRecordBytes = 4;  // uint32: class in the low 16 bits, instance above
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(path));
  const int64_t size = static_cast<int64_t>(data.size());
  if (size % kRecordBytes != 0) {
    return internal::ByteError(path, size - size % kRecordBytes,
                               "truncated label: file size " + std::to_string(size) +
                                   " is not a multiple of 4 bytes (uint32 per point)");
  }
  std::vector<uint32_t> labels(static_cast<size_t>(size / kRecordBytes));
  for (size_t i = 0; i < labels.size(); ++i) {
    labels[i] = internal::LoadLE<uint32_t>(data.data() + i * kRecordBytes);
  }
  return labels;
}

}  // namespace silhouette
