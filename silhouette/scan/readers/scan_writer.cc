// Writers for fixtures and tools: organized PCD (DATA binary), a spinning lidar's sweep
// as an unorganized PCD with a `ring` field, and 3DTK ".3d" + ".pose", all read back by
// the readers in this folder to the same grid (the sweep: by RingOrganizer).
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/scan/ring_organizer.h"

namespace silhouette {
namespace {

// Shortest text that reads back to the same double.
void AppendNumber(double v, std::string* out) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ec == std::errc() ? end : buf);
}

Status CheckScan(const Scan& scan, const std::string& path) {
  // Any range is writable; the structure and finiteness must hold.
  return scan.Validate(std::numeric_limits<double>::infinity()).WithPrefix(path);
}

Status WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::FailedPrecondition(path + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return Status::DataLoss(path + ": write failed");
  return Status::Ok();
}

}  // namespace

Status WritePcdBinary(const Scan& scan, const std::string& path) {
  SILHOUETTE_RETURN_IF_ERROR(CheckScan(scan, path));
  const Eigen::Quaterniond q = scan.pose.orientation.normalized();
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format (silhouette)\n"
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  out += "WIDTH " + std::to_string(scan.width) + "\nHEIGHT " + std::to_string(scan.height) +
         "\nVIEWPOINT";
  for (double v : {scan.pose.position.x(), scan.pose.position.y(), scan.pose.position.z(), q.w(),
                   q.x(), q.y(), q.z()}) {
    out += ' ';
    AppendNumber(v, &out);
  }
  out += "\nPOINTS " + std::to_string(scan.size()) + "\nDATA binary\n";
  const size_t header = out.size();
  out.resize(header + static_cast<size_t>(scan.size()) * 12);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  char* dst = out.data() + header;
  for (int i = 0; i < scan.size(); ++i, dst += 12) {
    const float xyz[3] = {scan.IsValid(i) ? scan.points[i].x() : nan,
                          scan.IsValid(i) ? scan.points[i].y() : nan,
                          scan.IsValid(i) ? scan.points[i].z() : nan};
    std::memcpy(dst, xyz, sizeof(xyz));
  }
  return WriteFile(path, out);
}

Status WritePcdRings(const Scan& scan, const std::string& path) {
  SILHOUETTE_RETURN_IF_ERROR(CheckScan(scan, path));
  if (scan.height > RingOrganizer::kMaxRings) {
    return Status::InvalidArgument(path + ": " + std::to_string(scan.height) + " rows exceed the " +
                                   std::to_string(RingOrganizer::kMaxRings) +
                                   " rings a reader takes");
  }
  const int valid = scan.CountValid();
  const Eigen::Quaterniond q = scan.pose.orientation.normalized();
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format (silhouette)\n"
      "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\n";
  out += "WIDTH " + std::to_string(valid) + "\nHEIGHT 1\nVIEWPOINT";
  for (double v : {scan.pose.position.x(), scan.pose.position.y(), scan.pose.position.z(), q.w(),
                   q.x(), q.y(), q.z()}) {
    out += ' ';
    AppendNumber(v, &out);
  }
  out += "\nPOINTS " + std::to_string(valid) + "\nDATA binary\n";
  constexpr size_t kRecord = 14;
  const size_t header = out.size();
  out.resize(header + static_cast<size_t>(valid) * kRecord);
  char* dst = out.data() + header;
  // Firing order: column by column, the beams of a firing from the lowest up.
  for (int col = 0; col < scan.width; ++col) {
    for (int row = 0; row < scan.height; ++row) {
      const int i = scan.Index(row, col);
      if (!scan.IsValid(i)) continue;
      const float xyz[3] = {scan.points[i].x(), scan.points[i].y(), scan.points[i].z()};
      const uint16_t ring = static_cast<uint16_t>(row);
      std::memcpy(dst, xyz, sizeof(xyz));
      std::memcpy(dst + sizeof(xyz), &ring, sizeof(ring));
      dst += kRecord;
    }
  }
  return WriteFile(path, out);
}

Status Write3dtk(const Scan& scan, const std::string& path) {
  SILHOUETTE_RETURN_IF_ERROR(CheckScan(scan, path));
  std::string out = std::to_string(scan.width) + " x " + std::to_string(scan.height) + "\n";
  out.reserve(out.size() + static_cast<size_t>(scan.size()) * 30);
  for (int i = 0; i < scan.size(); ++i) {
    if (!scan.IsValid(i)) {
      out += "0 0 0\n";  // 3DTK's "no point"; the reader marks it invalid
      continue;
    }
    const Eigen::Vector3d p = internal::PointTo3dtk(scan.points[i]);
    AppendNumber(p.x(), &out);
    out += ' ';
    AppendNumber(p.y(), &out);
    out += ' ';
    AppendNumber(p.z(), &out);
    out += '\n';
  }
  SILHOUETTE_RETURN_IF_ERROR(WriteFile(path, out));

  Eigen::Vector3d position_cm, euler_deg;
  internal::PoseTo3dtk(scan.pose, &position_cm, &euler_deg);
  std::string pose;
  for (int k = 0; k < 3; ++k) {
    AppendNumber(position_cm[k], &pose);
    pose += k < 2 ? ' ' : '\n';
  }
  for (int k = 0; k < 3; ++k) {
    AppendNumber(euler_deg[k], &pose);
    pose += k < 2 ? ' ' : '\n';
  }
  std::filesystem::path pose_path(path);
  pose_path.replace_extension(".pose");
  return WriteFile(pose_path.string(), pose);
}

}  // namespace silhouette
