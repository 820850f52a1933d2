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

// What is drawn for one required object (MeshSceneParams' variations).
struct Variation {
  bool short_person = false;
  double height_m = 0;
  const MeshModel* carried = nullptr;
  int carry_side = 0;        // 0 front, 1 left, 2 right
  double hand_height = 0.5;  // fraction of the carrier's height
  double carry_offset = 0;   // in [0, 1): gap and position along the body
  bool contact = false;
};

}  // namespace

Eigen::Affine3d PlacedObject::WorldFromMesh() const {
  return Eigen::Affine3d(world_from_object.matrix()) * Eigen::Scaling(scale);
}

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
  for (const auto& [p, name] : {std::pair{ceiling_probability, "ceiling_probability"},
                                {required_short_probability, "required_short_probability"},
                                {carry_probability, "carry_probability"},
                                {required_contact_probability, "required_contact_probability"}}) {
    if (!(p >= 0.0 && p <= 1.0)) return bad(name, "must lie in [0, 1]");
  }
  if (!(short_min_height_m > 0.0 && short_min_height_m <= short_max_height_m &&
        std::isfinite(short_max_height_m))) {
    return bad("short_min_height_m/short_max_height_m", "need 0 < min <= max");
  }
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
  // One draw per statement, so every compiler draws in this order (as arguments of one
  // call they came in the order the compiler chose: g++ drew y first, clang x).
  const double size_y = Uniform(room_rng, params.room_min_size_m.y(), params.room_max_size_m.y());
  const double size_x = Uniform(room_rng, params.room_min_size_m.x(), params.room_max_size_m.x());
  const Eigen::Vector2d size(size_x, size_y);
  const double top = Uniform(room_rng, params.ceiling_min_m, params.ceiling_max_m);
  const double back_gap = Uniform(room_rng, 0.5, 1.5);
  const double side_room = std::max(0.0, 0.5 * size.y() - 1.0);
  SceneWalls walls;
  const double side_offset = Uniform(room_rng, -side_room, side_room);
  walls.center = params.scanner_at_room_centre
                     ? Eigen::Vector2d::Zero()
                     : Eigen::Vector2d(0.5 * size.x() - back_gap, side_offset);
  walls.size_m = size;
  walls.top_m = top;
  if (params.walls) scene.walls = walls;
  std::mt19937_64 variation_rng = Stream(seed, 3);
  if (params.ceiling && Uniform(variation_rng, 0.0, 1.0) < params.ceiling_probability) {
    scene.ceiling = SceneCeiling{top, Eigen::Vector3d::UnitZ()};
  }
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
  if (params.scanner_follows_floor) {
    const Eigen::Vector3d up = scene.floor.normal.normalized();
    const Eigen::Quaterniond lean =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up);
    sample.scanner_pose.position =
        Eigen::Vector3d(0, 0, scene.floor.HeightAt(0, 0)) + params.scanner_height_m * up;
    sample.scanner_pose.orientation = lean * sample.scanner_pose.orientation;
  }

  // The objects: the required ones first (those placed in contact last), then random
  // classes.
  std::mt19937_64 rng = Stream(seed, 2);
  std::vector<std::string> wanted = params.required_classes;
  const size_t required = wanted.size();
  while (!drawn_classes.empty() && static_cast<int>(wanted.size()) < params.num_objects) {
    wanted.push_back(
        drawn_classes[std::uniform_int_distribution<size_t>(0, drawn_classes.size() - 1)(rng)]);
  }
  // The required objects' variations, from their own stream: a fixed number of draws per
  // required object, so that turning one variation on moves no other draw.
  std::vector<const MeshModel*> carried_models;
  for (const std::string& c : params.carried_classes) {
    for (const MeshModel* m : models[c]) carried_models.push_back(m);
  }
  std::vector<Variation> variations(wanted.size());
  for (size_t w = 0; w < required; ++w) {
    Variation& v = variations[w];
    v.short_person = Uniform(variation_rng, 0.0, 1.0) < params.required_short_probability;
    v.height_m = Uniform(variation_rng, params.short_min_height_m, params.short_max_height_m);
    const bool carry = Uniform(variation_rng, 0.0, 1.0) < params.carry_probability;
    const double pick = Uniform(variation_rng, 0.0, 1.0);
    if (carry && !carried_models.empty()) {
      v.carried = carried_models[std::min(carried_models.size() - 1,
                                          static_cast<size_t>(pick * carried_models.size()))];
    }
    v.carry_side = static_cast<int>(Uniform(variation_rng, 0.0, 3.0));  // front, left, right
    v.hand_height = Uniform(variation_rng, 0.4, 0.6);
    v.carry_offset = Uniform(variation_rng, 0.0, 1.0);
    v.contact = Uniform(variation_rng, 0.0, 1.0) < params.required_contact_probability;
  }
  std::vector<size_t> order;
  for (size_t w = 0; w < wanted.size(); ++w) {
    if (!(w < required && variations[w].contact)) order.push_back(w);
  }
  for (size_t w = 0; w < required; ++w) {
    if (variations[w].contact) order.push_back(w);
  }

  std::vector<Footprint> taken;              // with clearance, carried objects included
  std::vector<Footprint> taken_raw;          // the boxes themselves
  std::vector<std::pair<View, bool>> views;  // per placed footprint: view, required
  std::vector<MeshInstance> instances;
  const Eigen::Vector2d room_half = 0.5 * size;
  auto inside_room = [&](const Footprint& f, double margin) {
    for (const Eigen::Vector2d& c : f.Corners()) {
      if (((c - walls.center).cwiseAbs() - room_half).maxCoeff() >= -margin) return false;
    }
    return true;
  };
  for (size_t w : order) {
    const bool is_required = w < required;
    const Variation& var = variations[w];
    const std::vector<const MeshModel*>& choices = models[wanted[w]];
    const MeshModel& model =
        *choices[std::uniform_int_distribution<size_t>(0, choices.size() - 1)(rng)];
    SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const TriangleMesh> mesh, catalog.Mesh(model));
    const Eigen::AlignedBox3d box = mesh->Bounds();
    const double scale = var.short_person ? var.height_m / box.sizes().z() : 1.0;
    const Eigen::Vector3d extent = scale * box.sizes();
    // The carried object's box centre in the carrier's object frame.
    std::shared_ptr<const TriangleMesh> carried_mesh;
    Eigen::Vector3d carried_extent = Eigen::Vector3d::Zero(), carried_at = Eigen::Vector3d::Zero();
    // The body's own box (what touches in contact) and, with a carried object, the box
    // about the centre that covers both (what keeps other objects away).
    const Eigen::Vector2d body_half = 0.5 * extent.head<2>();
    Eigen::Vector2d half = body_half;
    if (var.carried != nullptr) {
      SILHOUETTE_ASSIGN_OR_RETURN(carried_mesh, catalog.Mesh(*var.carried));
      carried_extent = carried_mesh->Bounds().sizes();
      const double gap = 0.03 * var.carry_offset;
      const double along = (var.carry_offset - 0.5) * 0.2;  // +-10 cm along the body
      if (var.carry_side == 0) {
        carried_at =
            Eigen::Vector3d(0.5 * (extent.x() + carried_extent.x()) + gap, along * extent.y(), 0);
      } else {
        const double sign = var.carry_side == 1 ? 1.0 : -1.0;
        carried_at = Eigen::Vector3d(along * extent.x(),
                                     sign * (0.5 * (extent.y() + carried_extent.y()) + gap), 0);
      }
      carried_at.z() = var.hand_height * extent.z() - 0.5 * carried_extent.z();
      half = half.cwiseMax(carried_at.head<2>().cwiseAbs() + 0.5 * carried_extent.head<2>());
    }
    const Eigen::Vector2d inflate = Eigen::Vector2d::Constant(0.5 * params.clearance_m);
    const bool contact = is_required && var.contact && (params.walls || !taken.empty());
    bool placed = false;
    for (int attempt = 0; attempt < params.placement_attempts && !placed; ++attempt) {
      Eigen::Vector2d xy;
      double heading = 0;
      int touching = -1;  // index in taken of the object touched, -1: none or a wall
      if (!contact) {
        const double range = Uniform(rng, params.min_range_m, params.max_range_m);
        const double azimuth =
            Uniform(rng, -params.max_azimuth.radians(), params.max_azimuth.radians());
        heading = azimuth + kPi +
                  Uniform(rng, -params.heading_spread.radians(), params.heading_spread.radians());
        xy = range * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth));
      } else {
        const double spread =
            Uniform(rng, -params.heading_spread.radians(), params.heading_spread.radians());
        const double gap = Uniform(rng, 0.0, 0.02);
        const bool to_wall = params.walls && (taken.empty() || Uniform(rng, 0.0, 1.0) < 0.5);
        if (to_wall) {
          // A point on one of the walls ahead or beside; the footprint pushed inside.
          const int side = std::uniform_int_distribution<int>(0, 2)(rng);  // +x, +y, -y
          const double t = Uniform(rng, -1.0, 1.0);
          Eigen::Vector2d out_normal, on_wall;
          if (side == 0) {
            out_normal = Eigen::Vector2d::UnitX();
            on_wall = walls.center + Eigen::Vector2d(room_half.x(), t * room_half.y());
          } else {
            out_normal = Eigen::Vector2d(0.0, side == 1 ? 1.0 : -1.0);
            on_wall =
                walls.center + Eigen::Vector2d(t * room_half.x(), out_normal.y() * room_half.y());
          }
          heading = std::atan2(on_wall.y(), on_wall.x()) + kPi + spread;
          const Eigen::Vector2d fwd(std::cos(heading), std::sin(heading));
          const Footprint probe{on_wall, {fwd, Eigen::Vector2d(-fwd.y(), fwd.x())}, body_half};
          xy = on_wall - (probe.Radius(out_normal) + gap + 1e-4) * out_normal;
        } else {
          touching = std::uniform_int_distribution<int>(0, static_cast<int>(taken.size()) - 1)(rng);
          const Footprint& target = taken_raw[touching];
          const double dir = Uniform(rng, 0.0, 2.0 * kPi);
          const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
          heading = std::atan2(target.center.y(), target.center.x()) + kPi + spread;
          const Eigen::Vector2d fwd(std::cos(heading), std::sin(heading));
          Footprint probe{target.center, {fwd, Eigen::Vector2d(-fwd.y(), fwd.x())}, body_half};
          // Slide out along u until the boxes just part (the overlapping offsets along a
          // line form one interval: the boxes are convex).
          double lo = 0.0, hi = target.half.norm() + body_half.norm() + 0.01;
          for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            probe.center = target.center + mid * u;
            (Overlap(probe, target) ? lo : hi) = mid;
          }
          xy = target.center + (hi + gap) * u;
        }
        const double range = xy.norm();
        const double azimuth = std::atan2(xy.y(), xy.x());
        if (range < params.min_range_m || range > params.max_range_m ||
            std::abs(azimuth) > params.max_azimuth.radians()) {
          continue;
        }
      }
      const Eigen::Vector2d fwd(std::cos(heading), std::sin(heading));
      const Eigen::Vector2d left(-fwd.y(), fwd.x());
      const Footprint body{xy, {fwd, left}, body_half};
      Footprint f{xy, {fwd, left}, half + inflate};
      const Footprint held{xy + carried_at.x() * fwd + carried_at.y() * left,
                           {fwd, left},
                           0.5 * carried_extent.head<2>()};
      const bool carries = carried_mesh != nullptr;
      bool ok = DistanceToOrigin(f) >= kScannerClearanceM;
      ok = ok && (contact ? inside_room(body, 0.0) && (!carries || inside_room(held, 0.0))
                          : inside_room(f, 0.5 * params.clearance_m));
      for (size_t k = 0; k < taken.size() && ok; ++k) {
        ok = static_cast<int>(k) == touching
                 ? !Overlap(body, taken_raw[k]) && (!carries || !Overlap(held, taken_raw[k]))
                 : !Overlap(f, taken[k]);
      }
      if (ok && !params.occlude_required) {
        // A required object is hidden by no nearer object; no object hides a required one.
        const View v = ViewOf(f);
        for (const auto& [other, other_required] : views) {
          if (!(v.lo < other.hi && other.lo < v.hi)) continue;
          if ((!is_required && other_required && v.near < other.near) ||
              (is_required && !other_required && other.near < v.near)) {
            ok = false;
          }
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
      object.world_from_object =
          Eigen::Translation3d(xy.x(), xy.y(), base + scale * model.elevation_m) *
          Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ());
      object.size_m = extent;
      object.mesh = mesh;
      object.scale = scale;
      object.in_contact = contact;
      instances.push_back({mesh, object.WorldFromMesh(), model.class_name});
      const int32_t carrier_id = object.instance_id;
      const Eigen::Isometry3d carrier_pose = object.world_from_object;
      sample.objects.push_back(std::move(object));
      if (carried_mesh != nullptr) {
        PlacedObject held;
        held.instance_id = static_cast<int32_t>(sample.objects.size()) + 1;
        held.class_name = var.carried->class_name;
        held.model_id = var.carried->id;
        held.world_from_object = carrier_pose * Eigen::Translation3d(carried_at);
        held.size_m = carried_extent;
        held.mesh = carried_mesh;
        held.carried_by = carrier_id;
        instances.push_back({carried_mesh, held.WorldFromMesh(), held.class_name});
        sample.objects.push_back(std::move(held));
      }
      taken.push_back(f);
      taken_raw.push_back(body);
      views.emplace_back(ViewOf(f), is_required);
      placed = true;
    }
    if (!placed && is_required) {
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
