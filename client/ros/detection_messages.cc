#include "client/ros/detection_messages.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <vector>

namespace silhouette {
namespace {

silhouette_msgs::Detection3D Detection(const std_msgs::Header& header, const std::string& class_id,
                                       double score, double margin, int64_t model_version) {
  silhouette_msgs::Detection3D d;
  d.header = header;
  silhouette_msgs::ObjectHypothesis h;
  h.class_id = class_id;
  h.score = score;
  h.margin = margin;
  h.model_version = model_version;
  d.results.push_back(h);
  d.bbox.center.orientation.w = 1;
  return d;
}

// A stable colour per class name, so a class keeps its colour from message to message.
std_msgs::ColorRGBA ClassColour(const std::string& class_id) {
  const size_t h = std::hash<std::string>{}(class_id);
  std_msgs::ColorRGBA c;
  c.r = 0.3f + 0.7f * static_cast<float>(h & 0xff) / 255.f;
  c.g = 0.3f + 0.7f * static_cast<float>((h >> 8) & 0xff) / 255.f;
  c.b = 0.3f + 0.7f * static_cast<float>((h >> 16) & 0xff) / 255.f;
  c.a = 0.45f;
  return c;
}

}  // namespace

silhouette_msgs::Detection3DArray ScanDetectionsToRos(const v1::RecognizeScanResponse& response,
                                                      const std_msgs::Header& header) {
  silhouette_msgs::Detection3DArray out;
  out.header = header;
  for (const v1::Detection& d : response.detections()) {
    silhouette_msgs::Detection3D det =
        Detection(header, d.class_name(), d.score(), d.score() - d.threshold(), d.model_version());
    det.bbox.center.position.x = d.centroid().x();
    det.bbox.center.position.y = d.centroid().y();
    det.bbox.center.position.z = d.centroid().z();
    det.bbox.size.x = d.extent().x();
    det.bbox.size.y = d.extent().y();
    det.bbox.size.z = d.extent().z();
    det.num_points = static_cast<uint32_t>(std::max(0, d.num_points()));
    out.detections.push_back(det);
  }
  return out;
}

silhouette_msgs::Detection3DArray StereoDetectionsToRos(const v1::RecognizeStereoResponse& response,
                                                        const std_msgs::Header& header,
                                                        const sensor_msgs::CameraInfo& left_info) {
  silhouette_msgs::Detection3DArray out;
  out.header = header;
  if (response.class_name().empty()) return out;
  double score = 0;
  for (const v1::StereoCandidate& c : response.candidates()) {
    if (c.class_name() == response.class_name()) {
      score = c.score();
      break;
    }
  }
  silhouette_msgs::Detection3D det = Detection(header, response.class_name(), score, 0, 0);
  det.num_points = static_cast<uint32_t>(response.matches_size());
  std::vector<double> z;
  for (const v1::CurveFeatureMatch& m : response.matches()) z.push_back(m.point().z());
  const double fx = left_info.P[0], fy = left_info.P[5], cx = left_info.P[2], cy = left_info.P[6];
  if (!z.empty() && fx > 0 && fy > 0) {
    std::sort(z.begin(), z.end());
    const double depth = z[z.size() / 2];
    const v1::BoundingBox2D& b = response.bbox();
    det.bbox.center.position.x = (b.x() + 0.5 * b.width() - cx) * depth / fx;
    det.bbox.center.position.y = (b.y() + 0.5 * b.height() - cy) * depth / fy;
    det.bbox.center.position.z = depth;
    det.bbox.size.x = b.width() * depth / fx;
    det.bbox.size.y = b.height() * depth / fy;
    det.bbox.size.z = z.back() - z.front();
  }
  out.detections.push_back(det);
  return out;
}

visualization_msgs::MarkerArray DetectionMarkers(
    const silhouette_msgs::Detection3DArray& detections, const std::string& ns) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.header = detections.header;
  clear.ns = ns;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  int id = 0;
  for (const silhouette_msgs::Detection3D& d : detections.detections) {
    const silhouette_msgs::ObjectHypothesis& best = d.results.front();
    visualization_msgs::Marker box;
    box.header = detections.header;
    box.ns = ns;
    box.id = id++;
    box.type = visualization_msgs::Marker::CUBE;
    box.action = visualization_msgs::Marker::ADD;
    box.pose = d.bbox.center;
    // RViz draws nothing for a zero scale; a box too thin to see is still a mark.
    box.scale.x = std::max(d.bbox.size.x, 0.01);
    box.scale.y = std::max(d.bbox.size.y, 0.01);
    box.scale.z = std::max(d.bbox.size.z, 0.01);
    box.color = ClassColour(best.class_id);
    out.markers.push_back(box);

    visualization_msgs::Marker label = box;
    label.id = id++;
    label.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    label.pose.position.z += 0.5 * box.scale.z + 0.15;
    label.scale.x = label.scale.y = 0;
    label.scale.z = 0.15;  // text height, m
    label.color.r = label.color.g = label.color.b = label.color.a = 1;
    char text[128];
    if (best.model_version > 0) {
      std::snprintf(text, sizeof text, "%s %+.2f", best.class_id.c_str(), best.margin);
    } else {
      std::snprintf(text, sizeof text, "%s %.2f", best.class_id.c_str(), best.score);
    }
    label.text = text;
    out.markers.push_back(label);
  }
  return out;
}

}  // namespace silhouette
