// Translation between the wire types (silhouette.v1) and the library's plain types.
// The one place that knows both; used by the server and the CLI. Every error is
// InvalidArgument naming the request field ("scan.point_step: ...").
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/detect/detection.h"
#include "silhouette/detect/detector.h"
#include "silhouette/scan/scan.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

struct ConvertLimits {
  // Largest scan accepted, in points (protects memory; the 3DLS's largest is 721 x 500).
  int64_t max_points = 4'000'000;
  // Coordinates farther than this are absurd for any laser scanner.
  double max_range_m = 1000.0;
  // Largest colour image (stereo pairs, proto/stereo_convert.h), in pixels, checked
  // before decoding: a PNG of a few KB can claim gigapixels. 4096 x 4096 (48 MiB as
  // BGR) is well above the 640 x 480 the thesis used and any robot stereo head's.
  int64_t max_image_pixels = 4096 * 4096;
  // Longest calibration text (OpenCV YAML, ROS CameraInfo), bytes; real ones are ~2 KB.
  int64_t max_calibration_bytes = 1 << 20;
};

struct ScanFromWire {
  Scan scan;
  // Points on the wire (width * height); wire indices run over [0, wire_points).
  int64_t wire_points = 0;
  // Rows were reversed to put the lowest elevation first.
  bool rows_flipped = false;
  // Organized by ring: each wire point's cell, -1 for a point without a return (NaN
  // or (0,0,0)); empty otherwise.
  std::vector<int> cell_of_wire;
  // The scan cell of wire point i (0 <= i < wire_points); -1 when the point has no
  // cell (organized by ring, no return).
  int64_t WireToScanIndex(int64_t wire_index) const;
};

// Parses a PointCloud2-layout cloud. NaN points are invalid points (not errors);
// infinite or absurd coordinates, inconsistent sizes, missing x/y/z fields, big-endian
// data and scans with no valid point are InvalidArgument naming `field`. An
// unorganized cloud (height 1) with a field `ring` (the beam id, any integer type, as
// the Velodyne and Ouster drivers publish it) is organized by RingOrganizer: a row per
// ring; a ring id outside [0, RingOrganizer::kMaxRingId] is InvalidArgument. Other
// clouds keep their grid (height 1 stays one row).
Result<ScanFromWire> ScanFromProto(const v1::PointCloud& cloud, const ConvertLimits& limits,
                                   const std::string& field = "scan");
// Reads a scan file sent as bytes with the server's readers (ParseScanFile), then checks
// it as ScanFromProto checks a cloud. Wire points are the file's points in the file's
// order (cell_of_wire maps them), so indices and labels made on the file find their
// points. InvalidArgument naming `field` (".format", ".data", or the reader's message).
Result<ScanFromWire> ScanFromFileProto(const v1::ScanFile& file, const ConvertLimits& limits,
                                       const std::string& field = "scan_file");
// The scan of a message that carries a cloud or a file, exactly one (null: not set):
// InvalidArgument "<cloud_field>: missing" for neither, naming both for both.
Result<ScanFromWire> ScanFromCloudOrFile(const v1::PointCloud* cloud, const v1::ScanFile* file,
                                         const ConvertLimits& limits,
                                         const std::string& cloud_field,
                                         const std::string& file_field);
// Packs a scan as FLOAT32 x y z (point_step 12), NaN for invalid points.
void ScanToProto(const Scan& scan, v1::PointCloud* cloud);

Result<Eigen::Isometry3d> PoseFromProto(const v1::Pose& pose, const std::string& field);
void PoseToProto(const Eigen::Isometry3d& pose, v1::Pose* out);

// PNG or raw 8-bit image. InvalidArgument for undecodable data or a size mismatch.
Result<cv::Mat1b> GrayImageFromProto(const v1::GrayImage& image, const std::string& field);
void GrayImageToProto(const cv::Mat1b& image, v1::GrayImage* out);  // as PNG

// A request's options onto the detector's per-run options (views; descriptor names;
// margin). InvalidArgument for unknown descriptors or bad poses.
Status ApplyRecognizeOptions(const v1::RecognizeOptions& options, Detector::Options* run);

void RecognitionToProto(const Recognition& recognition, bool include_views, int valid_points,
                        v1::RecognizeScanResponse* out);

void ContourToProto(const std::vector<cv::Point>& points,
                    google::protobuf::RepeatedPtrField<v1::Point2i>* out);

}  // namespace silhouette
