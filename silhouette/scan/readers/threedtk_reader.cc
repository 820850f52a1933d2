// 3DTK ".3d" reader (the "uos" format of the Osnabrueck 3D scan repository) and the
// 3DTK <-> REP-103 frame conversions shared with the writer.
#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <vector>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette {
namespace internal {
namespace {

// p_rep103 = kAxes * p_3dtk: forward = z, left = -x, up = y. det = -1 (the frames differ
// in handedness), so a 3DTK rotation R becomes the proper rotation kAxes R kAxes^T.
Eigen::Matrix3d Axes() {
  Eigen::Matrix3d c;
  c << 0, 0, 1, -1, 0, 0, 0, 1, 0;
  return c;
}

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

Eigen::Vector3f PointFrom3dtk(double x_cm, double y_cm, double z_cm) {
  return Eigen::Vector3f(static_cast<float>(z_cm / 100.0), static_cast<float>(-x_cm / 100.0),
                         static_cast<float>(y_cm / 100.0));
}

Eigen::Vector3d PointTo3dtk(const Eigen::Vector3f& p_m) {
  const Eigen::Vector3d p = p_m.cast<double>();
  return Eigen::Vector3d(-p.y() * 100.0, p.z() * 100.0, p.x() * 100.0);
}

Pose PoseFrom3dtk(const Eigen::Vector3d& position_cm, const Eigen::Vector3d& euler_deg) {
  const Eigen::Vector3d a = euler_deg * kDegToRad;
  // EulerToMatrix4 in 3DTK's slam6d/globals.icc builds Rx * Ry * Rz (column-major).
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Eigen::Matrix3d c = Axes();
  Pose pose;
  pose.position = c * position_cm / 100.0;
  pose.orientation = Eigen::Quaterniond(c * r * c.transpose()).normalized();
  return pose;
}

void PoseTo3dtk(const Pose& pose, Eigen::Vector3d* position_cm, Eigen::Vector3d* euler_deg) {
  const Eigen::Matrix3d c = Axes();
  *position_cm = c.transpose() * pose.position * 100.0;
  const Eigen::Matrix3d r = c.transpose() * pose.orientation.normalized().toRotationMatrix() * c;
  // Inverse of R = Rx(a) Ry(b) Rz(g): r02 = sin b, r12 = -sin a cos b, r22 = cos a cos b,
  // r01 = -cos b sin g, r00 = cos b cos g.
  const double sb = std::clamp(r(0, 2), -1.0, 1.0);
  double a, b = std::asin(sb), g;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-r(1, 2), r(2, 2));
    g = std::atan2(-r(0, 1), r(0, 0));
  } else {  // gimbal lock: only a +- g is defined; put it all in a
    a = std::atan2(r(2, 1), r(1, 1));
    g = 0.0;
  }
  *euler_deg = Eigen::Vector3d(a, b, g) / kDegToRad;
}

}  // namespace internal

namespace {

using internal::LineCursor;
using internal::LineError;

// Reads "x y z" (cm) then "rx ry rz" (degrees); whitespace-separated like 3DTK's >>.
Result<Pose> ReadPoseFile(const std::string& path) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::string text, internal::ReadWholeFile(path));
  double v[6];
  int have = 0;
  LineCursor cursor(text);
  std::string_view line;
  std::string_view tok[6];
  while (have < 6 && cursor.Next(&line)) {
    const int nt = internal::SplitTokens(line, tok, 6);
    for (int t = 0; t < std::min(nt, 6) && have < 6; ++t) {
      if (!internal::ParseDouble(tok[t], &v[have]) || !std::isfinite(v[have])) {
        return LineError(path, cursor.line_number(),
                         "non-numeric pose value " + internal::Quote(tok[t]));
      }
      ++have;
    }
  }
  if (have < 6) {
    return LineError(
        path, cursor.line_number(),
        "expected 6 numbers (x y z in cm, rx ry rz in degrees), got " + std::to_string(have));
  }
  return internal::PoseFrom3dtk(Eigen::Vector3d(v[0], v[1], v[2]),
                                Eigen::Vector3d(v[3], v[4], v[5]));
}

// "W x H" as 3DTK's uosHeaderTest accepts it (we also allow extra blanks).
bool ParseGridHeader(const std::string_view* tok, int nt, int64_t* w, int64_t* h) {
  return nt == 3 && (tok[1] == "x" || tok[1] == "X") && internal::ParseInt64(tok[0], w) &&
         internal::ParseInt64(tok[2], h);
}

}  // namespace

Result<Scan> Read3dtk(const std::string& path, std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string text, internal::ReadWholeFile(path));
  SILHOUETTE_ASSIGN_OR_RETURN(Scan scan, Parse3dtk(text, path, cell_of_file_point));
  std::filesystem::path pose_path(path);
  pose_path.replace_extension(".pose");
  std::error_code ec;
  if (std::filesystem::exists(pose_path, ec)) {
    SILHOUETTE_ASSIGN_OR_RETURN(scan.pose, ReadPoseFile(pose_path.string()));
  }
  return scan;
}

Result<Scan> Parse3dtk(std::string_view text, const std::string& path,
                       std::vector<int>* cell_of_file_point) {
  LineCursor cursor(text);
  std::string_view line;
  std::string_view tok[3];
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> valid;
  int64_t width = 0, height = 0, header_line = 0;
  bool first = true;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points.reserve(text.size() / 24);  // typical "x y z" line length
  valid.reserve(text.size() / 24);
  while (cursor.Next(&line)) {
    const int nt = internal::SplitTokens(line, tok, 3);
    if (nt == 0) continue;
    if (first) {
      first = false;
      if (ParseGridHeader(tok, nt, &width, &height)) {
        header_line = cursor.line_number();
        // A point line takes at least 6 bytes ("0 0 0\n"): refuse grids the file cannot hold.
        const int64_t max_points = static_cast<int64_t>(text.size()) / 6;
        if (width <= 0 || height <= 0 || width > max_points || height > max_points ||
            width * height > max_points || width * height > INT_MAX) {
          return LineError(path, header_line,
                           "bad header " + internal::Quote(line) + ": a grid of " +
                               std::to_string(width) + " x " + std::to_string(height) +
                               " points cannot fit in " + std::to_string(text.size()) + " bytes");
        }
        points.reserve(static_cast<size_t>(width * height));
        valid.reserve(static_cast<size_t>(width * height));
        continue;
      }
    }
    if (nt < 3) {
      return LineError(path, cursor.line_number(),
                       "expected 'x y z', got " + std::to_string(nt) + " token(s)");
    }
    double c[3];
    for (int k = 0; k < 3; ++k) {
      if (!internal::ParseDouble(tok[k], &c[k])) {
        return LineError(path, cursor.line_number(),
                         "non-numeric token " + internal::Quote(tok[k]));
      }
    }
    const double range_cm = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const bool ok = std::isfinite(range_cm) && range_cm > 0.0 && range_cm < kThreeDtkMaxRangeCm;
    points.push_back(ok ? internal::PointFrom3dtk(c[0], c[1], c[2])
                        : Eigen::Vector3f::Constant(nan));
    valid.push_back(ok ? 1 : 0);
    if (points.size() > static_cast<size_t>(INT_MAX)) {
      return LineError(path, cursor.line_number(), "too many points");
    }
  }

  Scan scan;
  if (header_line > 0) {
    const int64_t expected = width * height;
    const int64_t got = static_cast<int64_t>(points.size());
    if (got != expected) {
      const std::string what = "header on line " + std::to_string(header_line) + " says " +
                               std::to_string(width) + " x " + std::to_string(height) + " = " +
                               std::to_string(expected) + " points, file has " +
                               std::to_string(got);
      if (got < expected) return Status::DataLoss(path + ": truncated: " + what);
      return Status::InvalidArgument(path + ": point count mismatch: " + what);
    }
    scan.width = static_cast<int>(width);
    scan.height = static_cast<int>(height);
    scan.points = std::move(points);
    scan.valid = std::move(valid);
    const bool flipped = OrientRowsUpward(scan);
    if (cell_of_file_point) *cell_of_file_point = StoredGridCells(scan.width, scan.height, flipped);
  } else {
    if (points.empty()) return Status::InvalidArgument(path + ": no points");
    Result<Scan> organized =
        ScanOrganizer(ScanOrganizer::Params{}).Organize(points, cell_of_file_point);
    if (!organized.ok()) return organized.status().WithPrefix(path);
    scan = std::move(organized).value();
  }
  return scan;
}

}  // namespace silhouette
