#include "tools/eval/range_protocol.h"

namespace silhouette::eval {

const char* ProtocolName(Protocol protocol) {
  return protocol == Protocol::kPaper ? "paper" : "wild";
}

std::optional<Protocol> ParseProtocol(const std::string& name) {
  if (name == "paper") return Protocol::kPaper;
  if (name == "wild") return Protocol::kWild;
  return std::nullopt;
}

const char* SensorName(Sensor sensor) {
  switch (sensor) {
    case Sensor::k3dls:
      return "3dls";
    case Sensor::kLidar64:
      return "lidar64";
    case Sensor::kDepthCamera:
      return "depthcam";
  }
  return "?";
}

std::optional<Sensor> ParseSensor(const std::string& name) {
  if (name == "3dls") return Sensor::k3dls;
  if (name == "lidar64") return Sensor::kLidar64;
  if (name == "depthcam") return Sensor::kDepthCamera;
  return std::nullopt;
}

Segmenter::Params SegmenterParamsFor(Sensor sensor, const LidarConditions& lidar) {
  Segmenter::Params params;
  if (sensor == Sensor::kLidar64) params.contours.min_area_px = lidar.min_contour_area_px;
  return params;
}

void ApplySensor(Sensor sensor, const LidarConditions& lidar, const DepthCameraConditions& camera,
                 bool outdoor, sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner) {
  if (sensor == Sensor::k3dls) return;
  if (sensor == Sensor::kDepthCamera) {
    *scanner = SyntheticScanner::Params::DepthCamera();
    scene->scanner_height_m = camera.mount_height_m;
    scene->min_range_m = camera.min_range_m;
    scene->max_range_m = camera.max_range_m;
    scene->max_azimuth = camera.max_azimuth;
    return;
  }
  *scanner = SyntheticScanner::Params::Hdl64e();
  scene->scanner_height_m = lidar.mount_height_m;
  scene->scanner_at_room_centre = true;
  scene->max_azimuth = Degrees(180);
  scene->min_range_m = lidar.min_range_m;
  scene->max_range_m = lidar.max_range_m;
  if (!outdoor) return;
  scene->walls = false;
  scene->ceiling = false;
  scene->room_min_size_m = Eigen::Vector2d::Constant(lidar.outdoor_min_size_m);
  scene->room_max_size_m = Eigen::Vector2d::Constant(lidar.outdoor_max_size_m);
  scene->num_objects = lidar.outdoor_objects;
}

void ApplyProtocol(Protocol protocol, Angle paper_heading_spread, const WildConditions& wild,
                   sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner) {
  if (protocol == Protocol::kPaper) {
    scene->heading_spread = paper_heading_spread;
    scene->occlude_required = false;
    return;
  }
  scene->heading_spread = wild.heading_spread;
  scene->floor = sim::FloorShape::kTilted;
  scene->max_floor_tilt = wild.max_floor_tilt;
  scene->scanner_follows_floor = true;
  scene->ceiling_probability = wild.ceiling_probability;
  scene->occlude_required = true;
  scene->required_short_probability = wild.short_probability;
  scene->carry_probability = wild.carry_probability;
  scene->required_contact_probability = wild.contact_probability;
  scanner->mixed_pixel_max_share = wild.mixed_pixel_max_share;
  scanner->dropout_probability = wild.dropout_probability;
  scanner->range_noise_per_m = wild.range_noise_per_m;
}

}  // namespace silhouette::eval
