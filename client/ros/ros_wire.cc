#include "client/ros/ros_wire.h"

#include <cstdio>

namespace silhouette {

void PointCloudFromRos(const sensor_msgs::PointCloud2& cloud, v1::PointCloud* out) {
  out->Clear();
  out->set_height(cloud.height);
  out->set_width(cloud.width);
  for (const sensor_msgs::PointField& f : cloud.fields) {
    v1::PointField* w = out->add_fields();
    w->set_name(f.name);
    w->set_offset(f.offset);
    // The two enumerations share their numbers (INT8 = 1 ... FLOAT64 = 8).
    w->set_datatype(static_cast<v1::PointField::DataType>(f.datatype));
    w->set_count(f.count);
  }
  out->set_is_bigendian(cloud.is_bigendian != 0);
  out->set_point_step(cloud.point_step);
  out->set_row_step(cloud.row_step);
  out->set_data(reinterpret_cast<const char*>(cloud.data.data()), cloud.data.size());
  out->set_is_dense(cloud.is_dense != 0);
  out->set_frame_id(cloud.header.frame_id);
}

void ColorImageFromRos(const sensor_msgs::Image& image, v1::ColorImage* out) {
  v1::RawImage* raw = out->mutable_raw();
  raw->set_width(image.width);
  raw->set_height(image.height);
  raw->set_encoding(image.encoding);
  raw->set_step(image.step);
  raw->set_data(reinterpret_cast<const char*>(image.data.data()), image.data.size());
}

std::string CameraInfoYaml(const sensor_msgs::CameraInfo& info) {
  // %.17g round-trips a double; the server parses with the C locale's decimal point.
  std::string yaml = "width: " + std::to_string(info.width) +
                     "\nheight: " + std::to_string(info.height) + "\nP: [";
  char number[32];
  for (size_t i = 0; i < info.P.size(); ++i) {
    std::snprintf(number, sizeof number, "%.17g", info.P[i]);
    yaml += (i ? ", " : "") + std::string(number);
  }
  return yaml + "]\n";
}

void StereoPairFromRos(const sensor_msgs::Image& left, const sensor_msgs::Image& right,
                       const sensor_msgs::CameraInfo& left_info,
                       const sensor_msgs::CameraInfo& right_info, v1::StereoPair* out) {
  ColorImageFromRos(left, out->mutable_left());
  ColorImageFromRos(right, out->mutable_right());
  v1::RosCameraInfoPair* infos = out->mutable_calibration()->mutable_ros_camera_info();
  infos->set_left_yaml(CameraInfoYaml(left_info));
  infos->set_right_yaml(CameraInfoYaml(right_info));
}

}  // namespace silhouette
