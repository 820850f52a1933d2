// The ROS 1 messages a robot publishes, as the service's wire types: the one place that
// packs them, used by silhouette_node and by `silhouette recognize FILE.bag`, so the same
// bytes reach the server whichever client sent them. Fields are copied as they are;
// the server checks them (proto/convert.h, proto/stereo_convert.h) and names the field
// it refuses, so nothing here refuses a message.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include <string>

#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// The cloud's grid, fields, layout and bytes, and header.frame_id; no sensor pose (the
// server then takes the cloud's frame as level, REP-103: x forward, z up).
void PointCloudFromRos(const sensor_msgs::PointCloud2& cloud, v1::PointCloud* out);

// Raw pixels with the image's encoding ("bgr8", "rgb8", "mono8" are what the server
// reads; any other is refused there, by name) and step.
void ColorImageFromRos(const sensor_msgs::Image& image, v1::ColorImage* out);

// A CameraInfo as the message dump the server's ROS calibration reader takes (width,
// height, P), so its checks apply: rectified, horizontal, the right camera's P[3] = -fx B.
std::string CameraInfoYaml(const sensor_msgs::CameraInfo& info);

// A rectified pair with both cameras' CameraInfo (stereo_image_proc's topics).
void StereoPairFromRos(const sensor_msgs::Image& left, const sensor_msgs::Image& right,
                       const sensor_msgs::CameraInfo& left_info,
                       const sensor_msgs::CameraInfo& right_info, v1::StereoPair* out);

}  // namespace silhouette
