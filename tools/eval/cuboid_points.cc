#include "tools/eval/cuboid_points.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace silhouette::eval {
namespace {

using nlohmann::json;

Status Bad(const std::string& where, const std::string& what) {
  return Status::InvalidArgument(where + ": " + what);
}

Status ReadString(const json& entry, const char* key, const std::string& where, std::string* out) {
  const auto it = entry.find(key);
  if (it == entry.end() || !it->is_string()) return Bad(where + "." + key, "expected a string");
  *out = it->get<std::string>();
  return Status::Ok();
}

Status ReadVector3(const json& entry, const char* key, const std::string& where,
                   Eigen::Vector3d* out) {
  const auto it = entry.find(key);
  if (it == entry.end() || !it->is_array() || it->size() != 3) {
    return Bad(where + "." + key, "expected an array of 3 numbers");
  }
  for (int a = 0; a < 3; ++a) {
    if (!(*it)[a].is_number()) return Bad(where + "." + key, "expected an array of 3 numbers");
    (*out)[a] = (*it)[a].get<double>();
    if (!std::isfinite((*out)[a])) return Bad(where + "." + key, "non-finite value");
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<Cuboid>> ReadSweepCuboids(const std::string& json_path) {
  std::ifstream in(json_path);
  if (!in) return Status::NotFound(json_path + ": cannot open file");
  // No exceptions: a parse error gives a discarded value.
  const json doc = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Bad(json_path, "not valid json");
  const auto list = doc.find("cuboids");
  if (list == doc.end() || !list->is_array()) {
    return Bad(json_path, "no \"cuboids\" array");
  }
  std::vector<Cuboid> out;
  for (size_t i = 0; i < list->size(); ++i) {
    const json& e = (*list)[i];
    const std::string where = json_path + ": cuboids[" + std::to_string(i) + "]";
    if (!e.is_object()) return Bad(where, "not an object");
    Cuboid c;
    SILHOUETTE_RETURN_IF_ERROR(ReadString(e, "category", where, &c.category));
    SILHOUETTE_RETURN_IF_ERROR(ReadString(e, "track_uuid", where, &c.track));
    SILHOUETTE_RETURN_IF_ERROR(ReadVector3(e, "center_xyz_m", where, &c.centre_m));
    SILHOUETTE_RETURN_IF_ERROR(ReadVector3(e, "size_lwh_m", where, &c.size_lwh_m));
    if ((c.size_lwh_m.array() < 0).any()) return Bad(where + ".size_lwh_m", "negative size");
    const auto yaw = e.find("yaw_rad");
    if (yaw == e.end() || !yaw->is_number() || !std::isfinite(yaw->get<double>())) {
      return Bad(where + ".yaw_rad", "expected a finite number");
    }
    c.yaw_rad = yaw->get<double>();
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<int> PointsInCuboid(const std::vector<Eigen::Vector3f>& points, const Cuboid& box) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector3d half = 0.5 * box.size_lwh_m;
  std::vector<int> inside;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d d = points[i].cast<double>() - box.centre_m;
    // R(yaw)^T d: the offset in the box's own axes.
    const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    // Written so that NaN is outside.
    if (std::abs(local.x()) <= half.x() && std::abs(local.y()) <= half.y() &&
        std::abs(local.z()) <= half.z()) {
      inside.push_back(static_cast<int>(i));
    }
  }
  return inside;
}

std::vector<LabelledObject> ObjectsOfCategory(const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<Cuboid>& cuboids,
                                              const std::string& category) {
  std::vector<LabelledObject> out;
  for (const Cuboid& box : cuboids) {
    if (box.category == category) out.push_back({box, PointsInCuboid(points, box)});
  }
  return out;
}

}  // namespace silhouette::eval
