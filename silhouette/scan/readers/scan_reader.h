// Reads laser scans from the file formats robots produce. Every reader returns an
// organized Scan (see scan.h) in metres in the REP-103 scanner frame; malformed input
// gives InvalidArgument/DataLoss naming the file and the line or byte offset.
#pragma once

#include <string>

#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// 3DTK ".3d": one "x y z [more]" per line in centimetres, 3DTK's left-handed frame
// (x right, y up, z forward), an optional first line "W x H" giving the grid; beside it
// an optional ".pose" file (position in cm, then Euler angles in degrees). Without the
// header the points are organized by ScanOrganizer. Max-range returns are invalid.
Result<Scan> Read3dtk(const std::string& path);

// PCD v0.7, DATA ascii / binary / binary_compressed (PCL's LZF form); fields x y z
// (others skipped); organized when HEIGHT > 1, else organized by ScanOrganizer.
Result<Scan> ReadPcd(const std::string& path);

// PLY, ascii or binary_little_endian, vertex x y z (float or double).
Result<Scan> ReadPly(const std::string& path);

// KITTI Velodyne ".bin": float32 x y z intensity per point, organized by ScanOrganizer.
Result<Scan> ReadKittiBin(const std::string& path);

// Picks the reader from the extension (.3d, .pcd, .ply, .bin).
Result<Scan> ReadScanFile(const std::string& path);

// Writers used by tools and tests to make fixtures.
Status WritePcdBinary(const Scan& scan, const std::string& path);
Status Write3dtk(const Scan& scan, const std::string& path);  // with "W x H" header + .pose

}  // namespace silhouette
