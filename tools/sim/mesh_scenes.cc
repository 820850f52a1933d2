#include "tools/sim/mesh_scenes.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "tools/sim/random_streams.h"

namespace silhouette::sim {
namespace {

constexpr double kPi = std::numbers::pi;
// No footprint comes nearer the scanner than this (the robot carrying it).
constexpr double kScannerClearanceM = 0.5;

// An oriented rectangle on the floor: centre, unit axes, half sizes.
struct Footprint {
  Eigen::Vector2d center;
  Eigen::Vector2d axis[2];
  Eigen::Vector2d half;

  std::vector<Eigen::Vector2d> Corners() const {
    std::vector<Eigen::Vector2d> c;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) c.push_back(center + sx * half[0] * axis[0] + sy * half[1] * axis[1]);
    }
    return c;
  }
  // Half the extent of the rectangle projected on unit direction u.
  double Radius(const Eigen::Vector2d& u) const {
    return half[0] * std::abs(axis[0].dot(u)) + half[1] * std::abs(axis[1].dot(u));
  }
};

// Separating axis test: the rectangles' own four axes suffice in 2D.
bool Overlap(const Footprint& a, const Footprint& b) {
  const Eigen::Vector2d d = b.center - a.center;
  for (const Footprint* f : {&a, &b}) {
    for (const Eigen::Vector2d& u : f->axis) {
      if (std::abs(d.dot(u)) > a.Radius(u) + b.Radius(u)) return false;
    }
  }
  return true;
}

double DistanceToOrigin(const Footprint& f) {
  const Eigen::Vector2d p = -f.center;
  const Eigen::Vector2d local(p.dot(f.axis[0]), p.dot(f.axis[1]));
  return (local.cwiseAbs() - f.half).cwiseMax(0.0).norm();
}

// Angular interval [lo, hi] (radians about the scanner) and nearest range of a footprint.
struct View {
  double lo, hi, near;
};
View ViewOf(const Footprint& f) {
  const double az = std::atan2(f.center.y(), f.center.x());
  double lo = 0.0, hi = 0.0, near = f.center.norm();
  for (const Eigen::Vector2d& c : f.Corners()) {
    double a = std::atan2(c.y(), c.x()) - az;
    a = std::remainder(a, 2.0 * kPi);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
    near = std::min(near, c.norm());
  }
  return {az + lo, az + hi, near};
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

Status MeshSceneParams::Validate() const {
  auto bad = [](const std::string& field, const std::string& what) {
    return Status::InvalidArgument("MeshSceneParams." + field + ": " + what);
  };
  if (!room_min_size_m.allFinite() || !room_max_size_m.allFinite() ||
      !(room_min_size_m.array() > 0.0).all() ||
      !(room_min_size_m.array() <= room_max_size_m.array()).all()) {
    return bad("room_min_size_m/room_max_size_m", "need 0 < min <= max per axis");
  }
  if (!(ceiling_min_m > scanner_height_m && ceiling_min_m <= ceiling_max_m) ||
      !std::isfinite(ceiling_max_m)) {
    return bad("ceiling_min_m/ceiling_max_m", "need scanner_height_m < min <= max");
  }
  if (!(max_floor_tilt.degrees() >= 0.0 && max_floor_tilt.degrees() <= 30.0)) {
    return bad("max_floor_tilt",
               "must lie in [0, 30] deg, got " + std::to_string(max_floor_tilt.degrees()));
  }
  if (!(max_undulation_m >= 0.0 && max_undulation_m <= 0.2)) {
    return bad("max_undulation_m", "must lie in [0, 0.2]");
  }
  if (num_objects < 0 || num_objects < static_cast<int>(required_classes.size())) {
    return bad("num_objects", "must be >= 0 and >= the number of required_classes, got " +
                                  std::to_string(num_objects));
  }
  if (!(min_range_m > 0.0 && min_range_m <= max_range_m && std::isfinite(max_range_m))) {
    return bad("min_range_m/max_range_m", "need 0 < min <= max");
  }
  if (!(max_azimuth.degrees() >= 0.0 && max_azimuth.degrees() <= 180.0)) {
    return bad("max_azimuth", "must lie in [0, 180] deg");
  }
  if (!(heading_spread.degrees() >= 0.0 && heading_spread.degrees() <= 180.0)) {
    return bad("heading_spread", "must lie in [0, 180] deg");
  }
  if (!(clearance_m >= 0.0 && std::isfinite(clearance_m))) {
    return bad("clearance_m", "must be finite and >= 0");
  }
  if (placement_attempts < 1) return bad("placement_attempts", "must be >= 1");
  if (!(scanner_height_m > 0.0 && std::isfinite(scanner_height_m))) {
    return bad("scanner_height_m", "must be finite and > 0");
  }
  if (!(std::abs(scanner_pitch.degrees()) <= 90.0)) {
    return bad("scanner_pitch", "must lie in [-90, 90] deg");
  }
  return embree.Validate();
}

Result<SyntheticScene> WithMeshes(SyntheticScene base, std::vector<MeshInstance> instances,
                                  const EmbreeGeometry::Params& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const EmbreeGeometry> geometry,
                              EmbreeGeometry::Build(std::move(instances), params));
  base.external = std::move(geometry);
  return base;
}

Result<MeshSceneSample> MakeMeshScene(const MeshSceneParams& params, const MeshCatalog& catalog,
                                      uint64_t seed) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  // Allowed models per class, in catalogue order.
  const std::set<std::string> allowed(params.model_ids.begin(), params.model_ids.end());
  for (const std::string& id : allowed) {
    if (catalog.Find(id) == nullptr) {
      return Status::InvalidArgument("MeshSceneParams.model_ids: unknown model \"" + id + "\"");
    }
  }
  std::map<std::string, std::vector<const MeshModel*>> models;
  for (const MeshModel& m : catalog.models()) {
    if (allowed.empty() || allowed.count(m.id)) models[m.class_name].push_back(&m);
  }
  for (const std::string& c : params.required_classes) {
    if (models[c].empty()) {
      return Status::InvalidArgument("MeshSceneParams.required_classes: no allowed model of \"" +
                                     c + "\" (catalogue classes: " + Join(catalog.classes()) + ")");
    }
  }
  std::vector<std::string> drawn_classes;
  for (const std::string& c : params.classes) {
    if (!models[c].empty()) drawn_classes.push_back(c);
  }

  MeshSceneSample sample;
  SyntheticScene& scene = sample.scene;

  // The room and the floor.
  std::mt19937_64 room_rng = Stream(seed, 1);
  const Eigen::Vector2d size(
      Uniform(room_rng, params.room_min_size_m.x(), params.room_max_size_m.x()),
      Uniform(room_rng, params.room_min_size_m.y(), params.room_max_size_m.y()));
  const double top = Uniform(room_rng, params.ceiling_min_m, params.ceiling_max_m);
  const double back_gap = Uniform(room_rng, 0.5, 1.5);
  const double side_room = std::max(0.0, 0.5 * size.y() - 1.0);
  SceneWalls walls;
  walls.center =
      Eigen::Vector2d(0.5 * size.x() - back_gap, Uniform(room_rng, -side_room, side_room));
  walls.size_m = size;
  walls.top_m = top;
  if (params.walls) scene.walls = walls;
  if (params.ceiling) scene.ceiling = SceneCeiling{top, Eigen::Vector3d::UnitZ()};
  if (params.floor != FloorShape::kFlat) {
    const double tilt = Uniform(room_rng, 0.0, params.max_floor_tilt.radians());
    const double dir = Uniform(room_rng, 0.0, 2.0 * kPi);
    scene.floor.normal = Eigen::Vector3d(std::sin(tilt) * std::cos(dir),
                                         std::sin(tilt) * std::sin(dir), std::cos(tilt));
  }
  if (params.floor == FloorShape::kUneven) {
    for (int i = 0; i < 2; ++i) {
      const double k = 2.0 * kPi / Uniform(room_rng, 1.0, 4.0);
      const double dir = Uniform(room_rng, 0.0, 2.0 * kPi);
      scene.floor.undulations.push_back({Eigen::Vector2d(k * std::cos(dir), k * std::sin(dir)),
                                         Uniform(room_rng, 0.0, params.max_undulation_m),
                                         Uniform(room_rng, 0.0, 2.0 * kPi)});
    }
  }
  sample.scanner_pose = ScannerPoseOnFloor(scene.floor, Eigen::Vector2d::Zero(),
                                           params.scanner_height_m, Angle(), params.scanner_pitch);

  // The objects: the required ones first, then random classes.
  std::mt19937_64 rng = Stream(seed, 2);
  std::vector<std::string> wanted = params.required_classes;
  const size_t required = wanted.size();
  while (!drawn_classes.empty() && static_cast<int>(wanted.size()) < params.num_objects) {
    wanted.push_back(
        drawn_classes[std::uniform_int_distribution<size_t>(0, drawn_classes.size() - 1)(rng)]);
  }
  std::vector<Footprint> taken;
  std::vector<View> required_views;
  std::vector<MeshInstance> instances;
  const Eigen::Vector2d room_half = 0.5 * size;
  for (size_t w = 0; w < wanted.size(); ++w) {
    const std::vector<const MeshModel*>& choices = models[wanted[w]];
    const MeshModel& model =
        *choices[std::uniform_int_distribution<size_t>(0, choices.size() - 1)(rng)];
    SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const TriangleMesh> mesh, catalog.Mesh(model));
    const Eigen::AlignedBox3d box = mesh->Bounds();
    const Eigen::Vector3d extent = box.sizes();
    bool placed = false;
    for (int attempt = 0; attempt < params.placement_attempts && !placed; ++attempt) {
      const double range = Uniform(rng, params.min_range_m, params.max_range_m);
      const double azimuth =
          Uniform(rng, -params.max_azimuth.radians(), params.max_azimuth.radians());
      const double heading =
          azimuth + kPi +
          Uniform(rng, -params.heading_spread.radians(), params.heading_spread.radians());
      const Eigen::Vector2d xy = range * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth));
      const Eigen::Vector2d fwd(std::cos(heading), std::sin(heading));
      Footprint f{xy,
                  {fwd, Eigen::Vector2d(-fwd.y(), fwd.x())},
                  0.5 * extent.head<2>() + Eigen::Vector2d::Constant(0.5 * params.clearance_m)};
      bool ok = DistanceToOrigin(f) >= kScannerClearanceM;
      for (const Eigen::Vector2d& c : f.Corners()) {
        ok = ok &&
             ((c - walls.center).cwiseAbs() - room_half).maxCoeff() < -0.5 * params.clearance_m;
      }
      for (const Footprint& other : taken) ok = ok && !Overlap(f, other);
      if (ok && !params.occlude_required && w >= required) {
        const View v = ViewOf(f);
        for (const View& r : required_views) {
          if (v.lo < r.hi && r.lo < v.hi && v.near < r.near) ok = false;
        }
      }
      if (!ok) continue;
      double base = scene.floor.HeightAt(xy.x(), xy.y());
      for (const Eigen::Vector2d& c : f.Corners())
        base = std::min(base, scene.floor.HeightAt(c.x(), c.y()));
      PlacedObject object;
      object.instance_id = static_cast<int32_t>(sample.objects.size()) + 1;
      object.class_name = model.class_name;
      object.model_id = model.id;
      object.world_from_object = Eigen::Translation3d(xy.x(), xy.y(), base + model.elevation_m) *
                                 Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ());
      object.size_m = extent;
      object.mesh = mesh;
      instances.push_back(
          {mesh, Eigen::Affine3d(object.world_from_object.matrix()), model.class_name});
      sample.objects.push_back(std::move(object));
      taken.push_back(f);
      if (w < required) required_views.push_back(ViewOf(f));
      placed = true;
    }
    if (!placed && w < required) {
      return Status::FailedPrecondition("MakeMeshScene: no room for required \"" + wanted[w] +
                                        "\" (model " + model.id + ") after " +
                                        std::to_string(params.placement_attempts) + " tries");
    }
  }

  const auto start = std::chrono::steady_clock::now();
  SILHOUETTE_ASSIGN_OR_RETURN(sample.geometry,
                              EmbreeGeometry::Build(std::move(instances), params.embree));
  sample.build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  scene.external = sample.geometry;
  return sample;
}

}  // namespace silhouette::sim
