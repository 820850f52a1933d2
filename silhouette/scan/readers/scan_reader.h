// Reads laser scans from the file formats robots produce. Every Read*() returning a Scan
// gives it organized (see scan.h) in metres in the REP-103 scanner frame (the KITTI
// points and SemanticKITTI labels readers keep the file's point order); malformed input
// gives InvalidArgument/DataLoss naming the file and the line or byte offset (a
// missing file: NotFound; over 1 GiB: ResourceExhausted). Sizes claimed by a header are
// checked against the file's size before anything is allocated. Stateless: thread-safe.
// cell_of_file_point, when not null, receives for each point of the file, in the file's
// order, its index in the returned scan (-1: a point the organized grid does not hold):
// per-point marks made on the file (e.g. labels) then find their points although rows
// were reversed (OrientRowsUpward) or an unorganized cloud was binned (ScanOrganizer).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// 3DTK ".3d": one "x y z [more]" per line in centimetres, 3DTK's left-handed frame
// (x right, y up, z forward), an optional first line "W x H" giving the grid; beside it
// an optional ".pose" file (position in cm, then Euler angles in degrees). Without the
// header the points are organized by ScanOrganizer. Max-range returns are invalid.
// With the header, points fill the grid row by row as written (a 2D scan line per row,
// as the 3DLS writes them), then OrientRowsUpward. Points at (0,0,0), non-finite or at
// least kThreeDtkMaxRangeCm from the scanner are invalid. The pose is converted to
// REP-103 metres: position p = (z, -x, y) / 100, rotation C * Rx(rx) Ry(ry) Rz(rz) * C^T
// with C the same axis map (3DTK's EulerToMatrix4 convention, world_from_scanner).
Result<Scan> Read3dtk(const std::string& path, std::vector<int>* cell_of_file_point = nullptr);

// The readers' parsers on bytes in memory (the readers read the whole file, then parse;
// the fuzz targets call these): `name` stands for the file in error messages. Parse3dtk
// reads no .pose file. Thread-safe; any input gives a Scan or an error, never a crash.
Result<Scan> Parse3dtk(std::string_view text, const std::string& name,
                       std::vector<int>* cell_of_file_point = nullptr);
Result<Scan> ParsePcd(std::string_view data, const std::string& name,
                      std::vector<int>* cell_of_file_point = nullptr);
Result<Scan> ParsePly(std::string_view data, const std::string& name,
                      std::vector<int>* cell_of_file_point = nullptr);
Result<Scan> ParseKittiBin(std::string_view data, const std::string& name,
                           std::vector<int>* cell_of_file_point = nullptr);
Result<std::vector<Eigen::Vector3f>> ParseKittiBinPoints(std::string_view data,
                                                         const std::string& name);

// The SICK scanners of the 3DTK example scans report "no return" as 3275-3276 cm; the
// farthest real return there is 3238 cm. Readings from this range on are invalid.
inline constexpr double kThreeDtkMaxRangeCm = 3270.0;

// PCD v0.7, DATA ascii / binary / binary_compressed (PCL's LZF form); fields x y z
// (others skipped); organized when HEIGHT > 1, else organized by ScanOrganizer, or by
// RingOrganizer when a field `ring` (the beam id, as lidar drivers publish it) is
// present. x y z must be TYPE F (SIZE 4 or 8), COUNT 1; ring TYPE I or U, COUNT 1, its
// values in [0, RingOrganizer::kMaxRingId] (else InvalidArgument naming the point).
// NaN/inf points are invalid cells, not errors. VIEWPOINT (tx ty tz qw qx qy qz)
// becomes the pose. Coordinates are kept as stored: PCL's Kinect clouds are in the
// camera optical frame, see ConvertOpticalToRep103 (organizer.h); OrientRowsUpward runs
// on the stored frame. HEIGHT 1 clouds are always reorganized, so a 1-row scan does not
// round-trip.
Result<Scan> ReadPcd(const std::string& path, std::vector<int>* cell_of_file_point = nullptr);

// PLY, ascii or binary_little_endian (big endian: Unimplemented), vertex x y z (float
// or double); other properties and elements before the vertices are skipped, lists
// included; elements after them (faces) are not read. Organized by ScanOrganizer, or
// by RingOrganizer when the vertex has an integer property `ring` (the beam id; a
// float or list `ring` is InvalidArgument, ids checked as in ReadPcd).
Result<Scan> ReadPly(const std::string& path, std::vector<int>* cell_of_file_point = nullptr);

// KITTI Velodyne ".bin": float32 x y z intensity per point, organized by ScanOrganizer
// (one row per laser ring). A size not a multiple of 16 is DataLoss at the cut record.
// When a ".ring" file of the same stem lies beside it (KittiRingPath: one uint8 beam
// id per point, in the .bin's order), the points are organized by RingOrganizer
// instead (one row per beam id); a .ring whose size is not the point count is
// InvalidArgument naming both files. ParseKittiBin reads no .ring file.
Result<Scan> ReadKittiBin(const std::string& path, std::vector<int>* cell_of_file_point = nullptr);

// "<dir>/<stem>.ring" for "<dir>/<stem>.bin", and its beam ids (one uint8 per point;
// errors as ReadWholeFile's: NotFound, ResourceExhausted). The caller checks the count.
std::string KittiRingPath(const std::string& bin_path);
Result<std::vector<int>> ReadKittiRings(const std::string& ring_path);

// The same file's points as stored, one per record in file order, not organized: for
// per-point labels such as SemanticKITTI's, and for CloudFloorLabeller. Errors as
// ReadKittiBin.
Result<std::vector<Eigen::Vector3f>> ReadKittiBinPoints(const std::string& path);

// SemanticKITTI ".label" beside a ".bin": one little-endian uint32 per point, in the
// .bin's order; the semantic class is label & 0xFFFF, the instance id label >> 16.
// NotFound when it cannot be opened; DataLoss at the cut record when the size is not a
// multiple of 4. The caller checks that the count matches the points.
Result<std::vector<uint32_t>> ReadSemanticKittiLabels(const std::string& path);

// Picks the reader from the extension (.3d, .pcd, .ply, .bin; any case). Another
// extension is InvalidArgument naming it.
Result<Scan> ReadScanFile(const std::string& path, std::vector<int>* cell_of_file_point = nullptr);
// The same on a file's bytes in memory (a scan file sent over the network): `format` is
// the extension without its dot ("3d", "pcd", "ply", "bin", any case), `name` stands for
// the file in messages. No side files (.pose, .ring) are read. InvalidArgument naming
// the format when it is none of those.
Result<Scan> ParseScanFile(std::string_view data, const std::string& format,
                           const std::string& name, std::vector<int>* cell_of_file_point = nullptr);

// Writers used by tools and tests to make fixtures; the readers give back the same
// grid (points to float precision, 3DTK: 1e-5 m), valid flags and pose. Invalid cells
// are written as NaN (PCD) or "0 0 0" (3DTK). 3DTK ranges from kThreeDtkMaxRangeCm on
// read back as invalid. InvalidArgument for an inconsistent scan, FailedPrecondition
// when the file cannot be created.
Status WritePcdBinary(const Scan& scan, const std::string& path);
Status Write3dtk(const Scan& scan, const std::string& path);  // with "W x H" header + .pose
// A spinning lidar's sweep as its driver publishes it: the valid cells only, in firing
// order (column by column), as an unorganized cloud (HEIGHT 1) with fields x y z and a
// uint16 `ring` = the cell's row (row 0 the lowest beam), VIEWPOINT the pose. ReadPcd
// organizes it by RingOrganizer into one row per ring (columns from the seam RingOrganizer
// picks, so they may be rotated against the grid's). InvalidArgument also for more rows
// than RingOrganizer::kMaxRings.
Status WritePcdRings(const Scan& scan, const std::string& path);

}  // namespace silhouette
