// Picks a reader from the file name's extension.
#include "silhouette/scan/readers/scan_reader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/ring_organizer.h"

namespace silhouette {
namespace internal {

Result<Scan> OrganizeList(const std::vector<Eigen::Vector3f>& points, const std::vector<int>* rings,
                          const std::string& path, std::vector<int>* cell_of_point) {
  Result<Scan> organized =
      rings ? RingOrganizer(RingOrganizer::Params{}).Organize(points, *rings, cell_of_point)
            : ScanOrganizer(ScanOrganizer::Params{}).Organize(points, cell_of_point);
  if (!organized.ok()) return organized.status().WithPrefix(path);
  return organized;
}

Result<std::vector<int>> CheckRingIds(const std::vector<int64_t>& ids, const std::string& path) {
  std::vector<int> out(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0 || ids[i] > RingOrganizer::kMaxRingId) {
      return Status::InvalidArgument(path + ": point " + std::to_string(i) + ": ring " +
                                     std::to_string(ids[i]) + " outside [0, " +
                                     std::to_string(RingOrganizer::kMaxRingId) + "]");
    }
    out[i] = static_cast<int>(ids[i]);
  }
  return out;
}

}  // namespace internal

Result<Scan> ReadScanFile(const std::string& path, std::vector<int>* cell_of_file_point) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".3d") return Read3dtk(path, cell_of_file_point);
  if (ext == ".pcd") return ReadPcd(path, cell_of_file_point);
  if (ext == ".ply") return ReadPly(path, cell_of_file_point);
  if (ext == ".bin") return ReadKittiBin(path, cell_of_file_point);
  return Status::InvalidArgument(path + ": unknown scan file extension '" + ext +
                                 "' (expected .3d, .pcd, .ply or .bin)");
}

Result<Scan> ParseScanFile(std::string_view data, const std::string& format,
                           const std::string& name, std::vector<int>* cell_of_file_point) {
  std::string f = format;
  std::transform(f.begin(), f.end(), f.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (f == "3d") return Parse3dtk(data, name, cell_of_file_point);
  if (f == "pcd") return ParsePcd(data, name, cell_of_file_point);
  if (f == "ply") return ParsePly(data, name, cell_of_file_point);
  if (f == "bin") return ParseKittiBin(data, name, cell_of_file_point);
  return Status::InvalidArgument(name + ": unknown scan file format '" + format +
                                 "' (expected 3d, pcd, ply or bin)");
}

}  // namespace silhouette
