#include "proto/convert.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "silhouette/descriptors/descriptor_kind.h"
#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/scan/ring_organizer.h"

namespace silhouette {
namespace {

using v1::PointField;

Status Bad(const std::string& field, const std::string& what) {
  return Status::InvalidArgument(field + ": " + what);
}

int DataTypeSize(PointField::DataType t) {
  switch (t) {
    case PointField::INT8:
    case PointField::UINT8:
      return 1;
    case PointField::INT16:
    case PointField::UINT16:
      return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32:
      return 4;
    case PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

struct FieldAccess {
  uint32_t offset = 0;
  bool is_double = false;
  bool found = false;
};

double ReadCoordinate(const char* p, const FieldAccess& f) {
  if (f.is_double) {
    double v;
    std::memcpy(&v, p + f.offset, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, p + f.offset, sizeof v);
  return v;
}

// An integer field's value (the caller checked type and bounds).
int64_t ReadInteger(const char* p, PointField::DataType t) {
  auto load = [p]<typename T>(T) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<int64_t>(v);
  };
  switch (t) {
    case PointField::INT8:
      return load(int8_t{});
    case PointField::UINT8:
      return load(uint8_t{});
    case PointField::INT16:
      return load(int16_t{});
    case PointField::UINT16:
      return load(uint16_t{});
    case PointField::INT32:
      return load(int32_t{});
    default:
      return load(uint32_t{});
  }
}

bool IsIntegerType(PointField::DataType t) {
  return t == PointField::INT8 || t == PointField::UINT8 || t == PointField::INT16 ||
         t == PointField::UINT16 || t == PointField::INT32 || t == PointField::UINT32;
}

}  // namespace

int64_t ScanFromWire::WireToScanIndex(int64_t wire_index) const {
  if (!cell_of_wire.empty()) return cell_of_wire[wire_index];
  if (!rows_flipped) return wire_index;
  const int64_t row = wire_index / scan.width, col = wire_index % scan.width;
  return (scan.height - 1 - row) * scan.width + col;
}

Result<ScanFromWire> ScanFromProto(const v1::PointCloud& cloud, const ConvertLimits& limits,
                                   const std::string& field) {
  if (cloud.width() == 0) return Bad(field + ".width", "must be positive");
  if (cloud.height() == 0) return Bad(field + ".height", "must be positive");
  const int64_t n = static_cast<int64_t>(cloud.width()) * cloud.height();
  if (n > limits.max_points) {
    return Bad(field, "width*height = " + std::to_string(n) + " exceeds the limit of " +
                          std::to_string(limits.max_points) + " points");
  }
  if (cloud.is_bigendian()) return Bad(field + ".is_bigendian", "big-endian data is not supported");
  FieldAccess axes[3];
  const char* names[3] = {"x", "y", "z"};
  // The beam id organizes unorganized clouds (height 1); others keep their grid.
  const PointField* ring = nullptr;
  for (int i = 0; i < cloud.fields_size(); ++i) {
    const PointField& f = cloud.fields(i);
    if (f.name() == "ring" && cloud.height() == 1) {
      const std::string where = field + ".fields[" + std::to_string(i) + "]";
      if (!IsIntegerType(f.datatype())) {
        return Bad(where, "field 'ring' must be an integer type (INT8 to UINT32)");
      }
      if (static_cast<uint64_t>(f.offset()) + DataTypeSize(f.datatype()) > cloud.point_step()) {
        return Bad(where + ".offset",
                   "field 'ring' ends past point_step " + std::to_string(cloud.point_step()));
      }
      ring = &f;
    }
    for (int a = 0; a < 3; ++a) {
      if (f.name() != names[a]) continue;
      if (f.datatype() != PointField::FLOAT32 && f.datatype() != PointField::FLOAT64) {
        return Bad(field + ".fields[" + std::to_string(i) + "]",
                   "field '" + f.name() + "' must be FLOAT32 or FLOAT64");
      }
      const int size = DataTypeSize(f.datatype());
      if (static_cast<uint64_t>(f.offset()) + size > cloud.point_step()) {
        return Bad(
            field + ".fields[" + std::to_string(i) + "].offset",
            "field '" + f.name() + "' ends past point_step " + std::to_string(cloud.point_step()));
      }
      axes[a] = {f.offset(), f.datatype() == PointField::FLOAT64, true};
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!axes[a].found)
      return Bad(field + ".fields", std::string("no field named '") + names[a] + "'");
  }
  const uint64_t row_bytes = static_cast<uint64_t>(cloud.width()) * cloud.point_step();
  if (cloud.row_step() < row_bytes) {
    return Bad(field + ".row_step",
               std::to_string(cloud.row_step()) +
                   " is less than width*point_step = " + std::to_string(row_bytes));
  }
  const uint64_t expected = static_cast<uint64_t>(cloud.row_step()) * cloud.height();
  if (cloud.data().size() != expected) {
    return Bad(field + ".data", "has " + std::to_string(cloud.data().size()) +
                                    " bytes but row_step*height = " + std::to_string(expected));
  }

  ScanFromWire out;
  Scan& scan = out.scan;
  scan.width = static_cast<int>(cloud.width());
  scan.height = static_cast<int>(cloud.height());
  scan.points.resize(n);
  scan.valid.assign(n, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const char* data = cloud.data().data();
  for (int64_t r = 0; r < scan.height; ++r) {
    const char* row = data + r * cloud.row_step();
    for (int64_t c = 0; c < scan.width; ++c) {
      const char* p = row + c * cloud.point_step();
      const double x = ReadCoordinate(p, axes[0]), y = ReadCoordinate(p, axes[1]),
                   z = ReadCoordinate(p, axes[2]);
      const int64_t i = r * scan.width + c;
      if (std::isnan(x) || std::isnan(y) || std::isnan(z)) {
        scan.points[i] = Eigen::Vector3f(nan, nan, nan);
        continue;
      }
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        return Bad(field + ".data", "point " + std::to_string(i) + " has an infinite coordinate");
      }
      const double range = std::sqrt(x * x + y * y + z * z);
      if (range > limits.max_range_m) {
        return Bad(field + ".data", "point " + std::to_string(i) + " is " + std::to_string(range) +
                                        " m away, beyond the " +
                                        std::to_string(limits.max_range_m) + " m limit");
      }
      scan.points[i] = Eigen::Vector3f(x, y, z);
      // (0,0,0) is how many drivers write "no return".
      scan.valid[i] = range > 0.0 ? 1 : 0;
    }
  }
  if (scan.CountValid() == 0) return Bad(field, "has no valid point (all NaN or zero)");
  SILHOUETTE_ASSIGN_OR_RETURN(Eigen::Isometry3d pose,
                              PoseFromProto(cloud.sensor_pose(), field + ".sensor_pose"));
  out.wire_points = n;
  if (ring != nullptr) {
    std::vector<int> rings(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      const int64_t id =
          ReadInteger(data + i * cloud.point_step() + ring->offset(), ring->datatype());
      if (id < 0 || id > RingOrganizer::kMaxRingId) {
        return Bad(field + ".data", "point " + std::to_string(i) + " has ring " +
                                        std::to_string(id) + " outside [0, " +
                                        std::to_string(RingOrganizer::kMaxRingId) + "]");
      }
      rings[i] = static_cast<int>(id);
    }
    // (0,0,0) "no return" points are dropped by the organizer as NaN ones are.
    Result<Scan> organized =
        RingOrganizer(RingOrganizer::Params{}).Organize(scan.points, rings, &out.cell_of_wire);
    if (!organized.ok()) return organized.status().WithPrefix(field);
    scan = std::move(organized).value();
  }
  scan.pose.position = pose.translation();
  scan.pose.orientation = Eigen::Quaterniond(pose.linear());
  if (ring == nullptr) out.rows_flipped = OrientRowsUpward(scan);
  SILHOUETTE_RETURN_IF_ERROR(scan.Validate(limits.max_range_m).WithPrefix(field));
  return out;
}

Result<ScanFromWire> ScanFromFileProto(const v1::ScanFile& file, const ConvertLimits& limits,
                                       const std::string& field) {
  if (file.data().empty()) return Bad(field + ".data", "empty");
  std::vector<int> cell_of_file_point;
  Result<Scan> parsed = ParseScanFile(file.data(), file.format(), field, &cell_of_file_point);
  if (!parsed.ok()) {
    // The readers name the file (`field` here); whatever their code, it is the
    // client's error.
    return Status::InvalidArgument(parsed.status().message());
  }
  Scan scan = std::move(parsed).value();
  if (file.optical_frame()) scan = ConvertOpticalToRep103(std::move(scan), &cell_of_file_point);
  // Through the cloud's own checks (limits, absurd coordinates, row order), so a file
  // is held to what a cloud is.
  v1::PointCloud cloud;
  ScanToProto(scan, &cloud);
  SILHOUETTE_ASSIGN_OR_RETURN(ScanFromWire checked, ScanFromProto(cloud, limits, field));
  std::vector<int> cell_of_wire(cell_of_file_point.size(), -1);
  for (size_t i = 0; i < cell_of_file_point.size(); ++i) {
    const int cell = cell_of_file_point[i];
    if (cell >= 0) cell_of_wire[i] = static_cast<int>(checked.WireToScanIndex(cell));
  }
  checked.wire_points = static_cast<int64_t>(cell_of_wire.size());
  checked.rows_flipped = false;
  checked.cell_of_wire = std::move(cell_of_wire);
  return checked;
}

Result<ScanFromWire> ScanFromCloudOrFile(const v1::PointCloud* cloud, const v1::ScanFile* file,
                                         const ConvertLimits& limits,
                                         const std::string& cloud_field,
                                         const std::string& file_field) {
  if (cloud != nullptr && file != nullptr) {
    return Bad(cloud_field, "set together with " + file_field + ": send one of the two");
  }
  if (file != nullptr) return ScanFromFileProto(*file, limits, file_field);
  if (cloud == nullptr) return Bad(cloud_field, "missing (or " + file_field + ")");
  return ScanFromProto(*cloud, limits, cloud_field);
}

void ScanToProto(const Scan& scan, v1::PointCloud* cloud) {
  cloud->Clear();
  cloud->set_width(scan.width);
  cloud->set_height(scan.height);
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    PointField* f = cloud->add_fields();
    f->set_name(names[a]);
    f->set_offset(4 * a);
    f->set_datatype(PointField::FLOAT32);
    f->set_count(1);
  }
  cloud->set_point_step(12);
  cloud->set_row_step(12 * scan.width);
  std::string data(static_cast<size_t>(scan.size()) * 12, '\0');
  const float nan = std::numeric_limits<float>::quiet_NaN();
  bool dense = true;
  for (int i = 0; i < scan.size(); ++i) {
    float xyz[3] = {nan, nan, nan};
    if (scan.IsValid(i)) {
      for (int a = 0; a < 3; ++a) xyz[a] = scan.points[i][a];
    } else {
      dense = false;
    }
    std::memcpy(data.data() + 12 * static_cast<size_t>(i), xyz, 12);
  }
  cloud->set_data(std::move(data));
  cloud->set_is_dense(dense);
  PoseToProto(scan.pose.ToIsometry(), cloud->mutable_sensor_pose());
}

Result<Eigen::Isometry3d> PoseFromProto(const v1::Pose& pose, const std::string& field) {
  const auto& p = pose.position();
  const auto& q = pose.orientation();
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()) ||
      std::abs(p.x()) > 1e6 || std::abs(p.y()) > 1e6 || std::abs(p.z()) > 1e6) {
    return Bad(field + ".position", "must be finite and within 1e6 m");
  }
  Eigen::Quaterniond quat(q.w(), q.x(), q.y(), q.z());
  if (!quat.coeffs().allFinite()) return Bad(field + ".orientation", "must be finite");
  if (quat.norm() == 0.0) {
    quat = Eigen::Quaterniond::Identity();  // unset message
  } else if (std::abs(quat.norm() - 1.0) > 1e-3) {
    return Bad(field + ".orientation",
               "must be a unit quaternion (norm " + std::to_string(quat.norm()) + ")");
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = quat.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return t;
}

void PoseToProto(const Eigen::Isometry3d& pose, v1::Pose* out) {
  out->mutable_position()->set_x(pose.translation().x());
  out->mutable_position()->set_y(pose.translation().y());
  out->mutable_position()->set_z(pose.translation().z());
  const Eigen::Quaterniond q(pose.linear());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
  out->mutable_orientation()->set_w(q.w());
}

Result<cv::Mat1b> GrayImageFromProto(const v1::GrayImage& image, const std::string& field) {
  cv::Mat1b out;
  if (image.has_png()) {
    const std::string& bytes = image.png();
    if (bytes.empty()) return Bad(field + ".png", "is empty");
    try {
      cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
      cv::Mat decoded = cv::imdecode(raw, cv::IMREAD_GRAYSCALE);
      if (decoded.empty()) return Bad(field + ".png", "could not be decoded as an image");
      out = decoded;
    } catch (const cv::Exception& e) {
      return Bad(field + ".png", std::string("could not be decoded: ") + e.what());
    }
    if (image.width() != 0 && (static_cast<uint32_t>(out.cols) != image.width() ||
                               static_cast<uint32_t>(out.rows) != image.height())) {
      return Bad(field, "decoded image is " + std::to_string(out.cols) + "x" +
                            std::to_string(out.rows) + " but width x height says " +
                            std::to_string(image.width()) + "x" + std::to_string(image.height()));
    }
  } else if (image.has_raw()) {
    if (image.width() == 0 || image.height() == 0)
      return Bad(field, "width and height must be positive");
    if (static_cast<uint64_t>(image.width()) * image.height() > 64ull << 20) {
      return Bad(field, "image larger than 64 Mpixel");
    }
    if (image.raw().size() != static_cast<uint64_t>(image.width()) * image.height()) {
      return Bad(field + ".raw",
                 "has " + std::to_string(image.raw().size()) + " bytes, expected width*height = " +
                     std::to_string(static_cast<uint64_t>(image.width()) * image.height()));
    }
    out = cv::Mat1b(static_cast<int>(image.height()), static_cast<int>(image.width()));
    std::memcpy(out.data, image.raw().data(), image.raw().size());
  } else {
    return Bad(field, "neither png nor raw is set");
  }
  return out;
}

void GrayImageToProto(const cv::Mat1b& image, v1::GrayImage* out) {
  out->set_width(image.cols);
  out->set_height(image.rows);
  std::vector<uchar> png;
  cv::imencode(".png", image, png);
  out->set_png(std::string(png.begin(), png.end()));
}

Status ApplyRecognizeOptions(const v1::RecognizeOptions& options, Detector::Options* run) {
  if (options.views_size() > 16) return Bad("options.views", "at most 16 views per request");
  if (options.views_size() > 0) {
    run->views.clear();
    for (int i = 0; i < options.views_size(); ++i) {
      SILHOUETTE_ASSIGN_OR_RETURN(
          Eigen::Isometry3d view,
          PoseFromProto(options.views(i), "options.views[" + std::to_string(i) + "]"));
      run->views.push_back(view);
    }
  }
  if (!std::isfinite(options.min_margin())) return Bad("options.min_margin", "must be finite");
  run->min_margin = options.min_margin();
  run->descriptors_to_use.clear();
  for (int i = 0; i < options.descriptors_size(); ++i) {
    const auto kind = DescriptorFromName(options.descriptors(i));
    if (!kind) {
      return Bad("options.descriptors[" + std::to_string(i) + "]",
                 "unknown descriptor '" + options.descriptors(i) + "'");
    }
    run->descriptors_to_use.push_back(*kind);
  }
  return Status::Ok();
}

void ContourToProto(const std::vector<cv::Point>& points,
                    google::protobuf::RepeatedPtrField<v1::Point2i>* out) {
  out->Reserve(static_cast<int>(points.size()));
  for (const cv::Point& p : points) {
    v1::Point2i* q = out->Add();
    q->set_x(p.x);
    q->set_y(p.y);
  }
}

void RecognitionToProto(const Recognition& recognition, bool include_views, int valid_points,
                        v1::RecognizeScanResponse* out) {
  for (const Detection& d : recognition.detections) {
    v1::Detection* p = out->add_detections();
    p->set_class_name(d.class_name);
    p->set_score(d.score);
    p->set_threshold(d.threshold);
    p->set_model_version(d.model_version);
    p->set_view_index(d.view_index);
    ContourToProto(d.contour.points, p->mutable_contour());
    p->mutable_bbox()->set_x(d.contour.bbox.x);
    p->mutable_bbox()->set_y(d.contour.bbox.y);
    p->mutable_bbox()->set_width(d.contour.bbox.width);
    p->mutable_bbox()->set_height(d.contour.bbox.height);
    p->mutable_centroid()->set_x(d.centroid_m.x());
    p->mutable_centroid()->set_y(d.centroid_m.y());
    p->mutable_centroid()->set_z(d.centroid_m.z());
    p->mutable_extent()->set_x(d.extent_m.x());
    p->mutable_extent()->set_y(d.extent_m.y());
    p->mutable_extent()->set_z(d.extent_m.z());
    p->set_num_points(d.num_points);
  }
  for (const auto& [stage, ms] : recognition.times.ms) {
    v1::StageTiming* t = out->add_timings();
    t->set_stage(stage);
    t->set_ms(ms);
  }
  out->set_contours_considered(recognition.contours_considered);
  out->set_valid_points(valid_points);
  if (!include_views) return;
  for (size_t v = 0; v < recognition.views.size(); ++v) {
    const ViewSegmentation& view = recognition.views[v];
    v1::ViewImage* image = out->add_views();
    image->set_view_index(static_cast<int>(v));
    GrayImageToProto(view.image.gray, image->mutable_range_image());
    for (const Contour& c : view.contours) {
      ContourToProto(c.points, image->add_contours()->mutable_points());
    }
  }
}

}  // namespace silhouette
