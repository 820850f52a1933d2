// Picks a reader from the file name's extension.
#include "silhouette/scan/readers/scan_reader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace silhouette {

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

}  // namespace silhouette
