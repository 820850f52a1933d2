#include "silhouette/synth/synthetic_scanner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "silhouette/synth/ray_hits.h"

namespace silhouette {
namespace {

using internal::CompiledBox;
using internal::CompiledCapsule;
using internal::CompiledPart;
using internal::HitPart;
using internal::HitSphere;
using internal::kInf;
using internal::kMinT;
using internal::kTiny;
using internal::Ray;

struct CompiledObject {
  std::vector<CompiledPart> parts;
  Eigen::Vector3d bound_center;  // a sphere holding every part, to skip missed objects
  double bound_radius;
};

// The floor as z = c0 + gx x + gy y + sum_i a_i sin(k_i . (x, y) + phase_i).
struct CompiledFloor {
  double c0, gx, gy;
  std::vector<FloorUndulation> waves;
  double amplitude;  // sum |a_i|: the surface stays within this of the plane
};

struct CompiledWalls {
  Eigen::Vector2d center, half;
  double cos_yaw, sin_yaw, top;
};

struct CompiledScene {
  CompiledFloor floor;
  std::optional<CompiledWalls> walls;
  std::optional<Eigen::Vector4d> ceiling;  // plane n . p = w as (n, w)
  std::vector<CompiledObject> objects;
  const ExternalGeometry* external = nullptr;  // owned by the SyntheticScene
  int external_objects = 0;
};

struct Hit {
  double t = kInf;
  SurfaceKind kind = SurfaceKind::kNone;
  int32_t instance = 0;
  const CompiledPart* part = nullptr;                // for analytic kObject; null for external ones
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // external hits: their normal
  bool bad_external = false;  // external hit broke the ExternalGeometry contract
};

// Vertical distance of the ray point at t above the floor plane is v0 + s t; the floor
// surface lies within `amplitude` of the plane, so only that slab of t is searched for
// the first sign change of g(t) = height above the surface, by steps that provably do
// not skip one; it is then refined by Newton steps kept inside the bracket (bisection
// where Newton would leave it).
double HitFloor(const Ray& ray, const CompiledFloor& f, double t_max) {
  const double v0 = ray.o.z() - (f.c0 + f.gx * ray.o.x() + f.gy * ray.o.y());
  const double s = ray.d.z() - f.gx * ray.d.x() - f.gy * ray.d.y();
  if (f.amplitude == 0.0) {
    if (s >= 0.0 || v0 <= 0.0) return kInf;
    const double t = v0 / -s;
    return t > kMinT && t <= t_max ? t : kInf;
  }
  const double a = f.amplitude;
  double t_lo = 0.0, t_hi = t_max;
  if (s < 0.0) {
    t_lo = std::max(0.0, (v0 - a) / -s);
    t_hi = std::min(t_max, (v0 + a) / -s);
  } else if (s > 0.0) {
    if (v0 > a) return kInf;
    t_hi = std::min(t_max, (a - v0) / s);
  } else if (std::abs(v0) > a) {
    return kInf;
  }
  if (!(t_lo < t_hi)) return kInf;

  // |d/dt of the undulations| <= sum |a_i omega_i|, so g falls at most at rate
  // `fall`: a step of g / fall cannot jump over a crossing (1D sphere tracing).
  double wave_rate = 0.0;
  for (const FloorUndulation& w : f.waves) {
    wave_rate += std::abs(w.amplitude_m * (w.wave_vector_per_m.x() * ray.d.x() +
                                           w.wave_vector_per_m.y() * ray.d.y()));
  }
  const double fall = wave_rate - s;
  if (fall <= 0.0) return kInf;  // g never decreases along the ray
  auto g = [&](double t, double* dg) {
    const double x = ray.o.x() + t * ray.d.x();
    const double y = ray.o.y() + t * ray.d.y();
    double value = v0 + s * t, slope = s;
    for (const FloorUndulation& w : f.waves) {
      const double omega =
          w.wave_vector_per_m.x() * ray.d.x() + w.wave_vector_per_m.y() * ray.d.y();
      const double phase = w.wave_vector_per_m.x() * x + w.wave_vector_per_m.y() * y + w.phase_rad;
      value -= w.amplitude_m * std::sin(phase);
      slope -= w.amplitude_m * omega * std::cos(phase);
    }
    if (dg != nullptr) *dg = slope;
    return value;
  };

  // A floor at 10 um: a crossing shallower than what that step can skip is a graze.
  constexpr double kMinStep = 1e-5;
  double ta = t_lo;
  double ga = g(ta, nullptr);
  if (ga <= 0.0) return ta > kMinT ? ta : kInf;  // starts on or under the surface
  double tb = ta;
  bool bracketed = false;
  for (int i = 0; i < 200000 && ta < t_hi; ++i) {
    tb = std::min(ta + std::max(ga / fall, kMinStep), t_hi);
    const double gb = g(tb, nullptr);
    if (gb <= 0.0) {
      bracketed = true;
      break;
    }
    ta = tb;
    ga = gb;
  }
  if (!bracketed) return kInf;
  double t = 0.5 * (ta + tb);
  for (int i = 0; i < 60 && tb - ta > 1e-10; ++i) {
    double dg = 0.0;
    const double gt = g(t, &dg);
    if (gt > 0.0) {
      ta = t;
    } else {
      tb = t;
    }
    if (std::abs(gt) < 1e-12) break;
    double next = dg != 0.0 ? t - gt / dg : ta - 1.0;
    if (!(next > ta && next < tb)) next = 0.5 * (ta + tb);
    t = next;
  }
  return t > kMinT ? t : kInf;
}

// Walls as a 2D slab test in the room frame: the ray may leave the room (from inside)
// or enter it (from outside); a hit above the wall top passes over.
double HitWalls(const Ray& ray, const CompiledWalls& w) {
  const double px = ray.o.x() - w.center.x(), py = ray.o.y() - w.center.y();
  const double o[2] = {w.cos_yaw * px + w.sin_yaw * py, -w.sin_yaw * px + w.cos_yaw * py};
  const double d[2] = {w.cos_yaw * ray.d.x() + w.sin_yaw * ray.d.y(),
                       -w.sin_yaw * ray.d.x() + w.cos_yaw * ray.d.y()};
  double t_near = -kInf, t_far = kInf;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < kTiny) {
      if (std::abs(o[i]) > w.half[i]) return kInf;
      continue;
    }
    double t1 = (-w.half[i] - o[i]) / d[i];
    double t2 = (w.half[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_far < t_near) return kInf;
  for (double t : {t_near, t_far}) {
    if (t > kMinT && t < kInf && ray.o.z() + t * ray.d.z() <= w.top) return t;
  }
  return kInf;
}

double HitCeiling(const Ray& ray, const Eigen::Vector4d& plane) {
  const Eigen::Vector3d n = plane.head<3>();
  const double nd = n.dot(ray.d);
  if (std::abs(nd) < kTiny) return kInf;
  const double t = (plane[3] - n.dot(ray.o)) / nd;
  return t > kMinT ? t : kInf;
}

Hit CastRay(const Ray& ray, const CompiledScene& scene, double t_max) {
  Hit hit;
  hit.t = t_max;
  auto take = [&](double t, SurfaceKind kind, int32_t instance,
                  const CompiledPart* part = nullptr) {
    if (t < hit.t) hit = {t, kind, instance, part};
  };
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const CompiledObject& obj = scene.objects[k];
    const double bound = HitSphere(ray, obj.bound_center, obj.bound_radius);
    const bool inside =
        (ray.o - obj.bound_center).squaredNorm() <= obj.bound_radius * obj.bound_radius;
    if (!inside && bound >= hit.t) continue;
    for (const CompiledPart& part : obj.parts) {
      take(HitPart(ray, part), SurfaceKind::kObject, static_cast<int32_t>(k + 1), &part);
    }
  }
  if (scene.walls) take(HitWalls(ray, *scene.walls), SurfaceKind::kWall, 0);
  if (scene.ceiling) take(HitCeiling(ray, *scene.ceiling), SurfaceKind::kCeiling, 0);
  if (scene.external != nullptr) {
    const std::optional<ExternalGeometry::Hit> e = scene.external->Intersect(ray.o, ray.d, hit.t);
    if (e && e->distance_m < hit.t) {
      const bool valid = e->object >= 0 && e->object < scene.external_objects &&
                         e->distance_m > 0.0 && e->normal.allFinite();
      const int32_t first_id = static_cast<int32_t>(scene.objects.size()) + 1;
      take(e->distance_m, SurfaceKind::kObject, valid ? first_id + e->object : 0);
      hit.normal = e->normal;
      hit.bad_external = !valid;
    }
  }
  take(HitFloor(ray, scene.floor, hit.t), SurfaceKind::kFloor, 0);
  if (hit.kind == SurfaceKind::kNone) hit.t = kInf;
  return hit;
}

// Index of the largest |v[i]| / half[i]: the face of a box a surface point lies on.
template <int N>
int DominantAxis(const Eigen::Matrix<double, N, 1>& v, const Eigen::Matrix<double, N, 1>& half) {
  int axis = 0;
  for (int i = 1; i < N; ++i) {
    if (std::abs(v[i]) / half[i] > std::abs(v[axis]) / half[axis]) axis = i;
  }
  return axis;
}

// Unit normal of the surface hit at world point q, facing the ray.
Eigen::Vector3d SurfaceNormal(const CompiledScene& scene, const Hit& hit, const Ray& ray,
                              const Eigen::Vector3d& q) {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  switch (hit.kind) {
    case SurfaceKind::kFloor: {
      const CompiledFloor& f = scene.floor;
      double hx = f.gx, hy = f.gy;  // gradient of the height field
      for (const FloorUndulation& w : f.waves) {
        const double c = w.amplitude_m * std::cos(w.wave_vector_per_m.x() * q.x() +
                                                  w.wave_vector_per_m.y() * q.y() + w.phase_rad);
        hx += c * w.wave_vector_per_m.x();
        hy += c * w.wave_vector_per_m.y();
      }
      n = Eigen::Vector3d(-hx, -hy, 1.0);
      break;
    }
    case SurfaceKind::kCeiling:
      n = scene.ceiling->head<3>();
      break;
    case SurfaceKind::kWall: {
      const CompiledWalls& w = *scene.walls;
      const double px = q.x() - w.center.x(), py = q.y() - w.center.y();
      const Eigen::Vector2d local(w.cos_yaw * px + w.sin_yaw * py,
                                  -w.sin_yaw * px + w.cos_yaw * py);
      const Eigen::Vector2d axis = DominantAxis<2>(local, w.half) == 0
                                       ? Eigen::Vector2d(w.cos_yaw, w.sin_yaw)
                                       : Eigen::Vector2d(-w.sin_yaw, w.cos_yaw);
      n = Eigen::Vector3d(axis.x(), axis.y(), 0.0);
      break;
    }
    case SurfaceKind::kObject:
      if (hit.part == nullptr) {
        n = hit.normal;
        break;
      }
      switch (hit.part->index()) {
        case 0:
          n = q - std::get<0>(*hit.part).center;
          break;
        case 1: {
          const CompiledCapsule& c = std::get<1>(*hit.part);
          const double u = std::clamp((q - c.a).dot(c.u), 0.0, c.length);
          n = q - (c.a + u * c.u);
          break;
        }
        case 2: {
          const VerticalCylinder& c = std::get<2>(*hit.part);
          const Eigen::Vector3d radial(q.x() - c.base_center.x(), q.y() - c.base_center.y(), 0.0);
          const double side = std::abs(radial.norm() - c.radius_m);
          const double bottom = std::abs(q.z() - c.base_center.z());
          const double top = std::abs(q.z() - c.base_center.z() - c.height_m);
          n = side <= std::min(bottom, top) ? radial : Eigen::Vector3d::UnitZ();
          break;
        }
        default: {
          const CompiledBox& b = std::get<3>(*hit.part);
          const Eigen::Vector3d local = b.box_from_world * (q - b.center);
          n = b.box_from_world.row(DominantAxis<3>(local, b.half)).transpose();
          break;
        }
      }
      break;
    default:
      break;
  }
  n.normalize();
  return n.dot(ray.d) > 0.0 ? -n : n;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string PartName(size_t object, size_t part) {
  return "scene.objects[" + std::to_string(object) + "].parts[" + std::to_string(part) + "]";
}

// Validates one part and compiles it, with its bounding sphere.
Status CompilePart(const Primitive& p, const std::string& name, CompiledPart* out,
                   Eigen::Vector3d* bc, double* br) {
  if (const auto* s = std::get_if<Sphere>(&p)) {
    if (!Finite(s->center) || !(s->radius_m > 0.0) || !std::isfinite(s->radius_m)) {
      return Status::InvalidArgument(name + ": sphere needs a finite center and radius_m > 0");
    }
    *out = *s;
    *bc = s->center;
    *br = s->radius_m;
  } else if (const auto* c = std::get_if<Capsule>(&p)) {
    if (!Finite(c->a) || !Finite(c->b) || !(c->radius_m > 0.0) || !std::isfinite(c->radius_m)) {
      return Status::InvalidArgument(name + ": capsule needs finite ends and radius_m > 0");
    }
    CompiledCapsule cc{c->a, c->b, Eigen::Vector3d::UnitZ(), (c->b - c->a).norm(), c->radius_m};
    if (cc.length > kTiny) cc.u = (c->b - c->a) / cc.length;
    *out = cc;
    *bc = 0.5 * (c->a + c->b);
    *br = 0.5 * cc.length + c->radius_m;
  } else if (const auto* v = std::get_if<VerticalCylinder>(&p)) {
    if (!Finite(v->base_center) || !(v->radius_m > 0.0) || !(v->height_m > 0.0) ||
        !std::isfinite(v->radius_m) || !std::isfinite(v->height_m)) {
      return Status::InvalidArgument(
          name + ": cylinder needs a finite base, radius_m > 0 and height_m > 0");
    }
    *out = *v;
    *bc = v->base_center + Eigen::Vector3d(0, 0, 0.5 * v->height_m);
    *br = std::hypot(v->radius_m, 0.5 * v->height_m);
  } else {
    const auto& b = std::get<OrientedBox>(p);
    if (!Finite(b.center) || !Finite(b.half_extents_m) || (b.half_extents_m.array() <= 0.0).any() ||
        !b.orientation.coeffs().allFinite() || b.orientation.norm() < 1e-9) {
      return Status::InvalidArgument(
          name + ": box needs a finite center, half_extents_m > 0 and a non-zero orientation");
    }
    *out = CompiledBox{b.center, b.half_extents_m,
                       b.orientation.normalized().toRotationMatrix().transpose()};
    *bc = b.center;
    *br = b.half_extents_m.norm();
  }
  return Status::Ok();
}

Result<CompiledScene> Compile(const SyntheticScene& scene) {
  CompiledScene out;
  const SceneFloor& f = scene.floor;
  if (!Finite(f.normal) || !Finite(f.point) || !(f.normal.z() > 1e-6 * f.normal.norm())) {
    return Status::InvalidArgument("scene.floor.normal: must be finite and face up (z > 0)");
  }
  out.floor.gx = -f.normal.x() / f.normal.z();
  out.floor.gy = -f.normal.y() / f.normal.z();
  out.floor.c0 = f.point.z() - out.floor.gx * f.point.x() - out.floor.gy * f.point.y();
  out.floor.amplitude = 0.0;
  for (size_t i = 0; i < f.undulations.size(); ++i) {
    const FloorUndulation& w = f.undulations[i];
    if (!w.wave_vector_per_m.allFinite() || !std::isfinite(w.amplitude_m) ||
        !std::isfinite(w.phase_rad)) {
      return Status::InvalidArgument("scene.floor.undulations[" + std::to_string(i) +
                                     "]: must be finite");
    }
    if (w.amplitude_m == 0.0) continue;
    out.floor.waves.push_back(w);
    out.floor.amplitude += std::abs(w.amplitude_m);
  }
  if (scene.walls) {
    const SceneWalls& w = *scene.walls;
    if (!w.center.allFinite() || !(w.size_m.array() > 0.0).all() || !w.size_m.allFinite() ||
        !std::isfinite(w.top_m) || !std::isfinite(w.yaw.radians())) {
      return Status::InvalidArgument("scene.walls: needs finite center, top_m, yaw and size_m > 0");
    }
    out.walls = CompiledWalls{w.center, 0.5 * w.size_m, std::cos(w.yaw.radians()),
                              std::sin(w.yaw.radians()), w.top_m};
  }
  if (scene.ceiling) {
    const SceneCeiling& c = *scene.ceiling;
    if (!Finite(c.normal) || c.normal.norm() < 1e-9 || !std::isfinite(c.height_m)) {
      return Status::InvalidArgument("scene.ceiling: needs a finite height_m and non-zero normal");
    }
    const Eigen::Vector3d n = c.normal.normalized();
    out.ceiling = Eigen::Vector4d(n.x(), n.y(), n.z(), n.z() * c.height_m);
  }
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& obj = scene.objects[k];
    CompiledObject co;
    std::vector<Eigen::Vector3d> centers;
    std::vector<double> radii;
    for (size_t j = 0; j < obj.parts.size(); ++j) {
      CompiledPart part;
      Eigen::Vector3d bc;
      double br = 0.0;
      SILHOUETTE_RETURN_IF_ERROR(CompilePart(obj.parts[j], PartName(k, j), &part, &bc, &br));
      co.parts.push_back(part);
      centers.push_back(bc);
      radii.push_back(br);
    }
    co.bound_center = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& c : centers) co.bound_center += c;
    if (!centers.empty()) co.bound_center /= static_cast<double>(centers.size());
    co.bound_radius = 0.0;
    for (size_t j = 0; j < centers.size(); ++j) {
      co.bound_radius = std::max(co.bound_radius, (centers[j] - co.bound_center).norm() + radii[j]);
    }
    out.objects.push_back(std::move(co));
  }
  if (scene.external != nullptr) {
    out.external = scene.external.get();
    out.external_objects = scene.external->num_objects();
    if (out.external_objects < 0) {
      return Status::InvalidArgument("scene.external: num_objects() is negative");
    }
  }
  return out;
}

double Lerp(double lo, double hi, int i, int n) {
  return n > 1 ? lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1)
               : 0.5 * (lo + hi);
}

}  // namespace

double SceneFloor::HeightAt(double x, double y) const {
  double z = point.z() - (normal.x() * (x - point.x()) + normal.y() * (y - point.y())) / normal.z();
  for (const FloorUndulation& w : undulations) {
    z += w.amplitude_m *
         std::sin(w.wave_vector_per_m.x() * x + w.wave_vector_per_m.y() * y + w.phase_rad);
  }
  return z;
}

Pose ScannerPoseOnFloor(const SceneFloor& floor, const Eigen::Vector2d& xy, double height_m,
                        Angle yaw, Angle pitch, Angle roll) {
  Pose pose;
  pose.position = Eigen::Vector3d(xy.x(), xy.y(), floor.HeightAt(xy.x(), xy.y()) + height_m);
  pose.orientation = Eigen::AngleAxisd(yaw.radians(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(pitch.radians(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll.radians(), Eigen::Vector3d::UnitX());
  return pose;
}

Status SyntheticScanner::Params::Validate() const {
  if (points_per_line < 2) {
    return Status::InvalidArgument("SyntheticScanner.Params.points_per_line: must be >= 2, got " +
                                   std::to_string(points_per_line));
  }
  if (lines < 2) {
    return Status::InvalidArgument("SyntheticScanner.Params.lines: must be >= 2, got " +
                                   std::to_string(lines));
  }
  if (!(horizontal_fov.degrees() > 0.0 && horizontal_fov.degrees() <= 360.0)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.horizontal_fov: must lie in (0, 360] deg, got " +
        std::to_string(horizontal_fov.degrees()));
  }
  if (geometry == Geometry::kPinholeCamera && !(horizontal_fov.degrees() < 170.0)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.horizontal_fov: a pinhole camera's must be below 170 deg, "
        "got " +
        std::to_string(horizontal_fov.degrees()));
  }
  if (!(min_elevation.degrees() >= -90.0 && max_elevation.degrees() <= 90.0 &&
        min_elevation.radians() < max_elevation.radians())) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.min_elevation/max_elevation: need -90 <= min < max <= 90 deg");
  }
  if (!(range_noise_sigma_m >= 0.0) || !std::isfinite(range_noise_sigma_m)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.range_noise_sigma_m: must be finite and >= 0");
  }
  if (!(max_range_m > 0.0) || !std::isfinite(max_range_m)) {
    return Status::InvalidArgument("SyntheticScanner.Params.max_range_m: must be finite and > 0");
  }
  if (!(dropout_probability >= 0.0 && dropout_probability <= 1.0)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.dropout_probability: must lie in [0, 1]");
  }
  if (!(range_noise_per_m >= 0.0 && range_noise_per_m <= 1.0)) {
    return Status::InvalidArgument("SyntheticScanner.Params.range_noise_per_m: must lie in [0, 1]");
  }
  if (!(mixed_pixel_max_share >= 0.0 && mixed_pixel_max_share <= 1.0)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.mixed_pixel_max_share: must lie in [0, 1]");
  }
  if (!(mixed_pixel_min_jump_m >= 0.0) || !std::isfinite(mixed_pixel_min_jump_m)) {
    return Status::InvalidArgument(
        "SyntheticScanner.Params.mixed_pixel_min_jump_m: must be finite and >= 0");
  }
  if (!row_elevations.empty()) {
    if (row_elevations.size() != static_cast<size_t>(lines)) {
      return Status::InvalidArgument(
          "SyntheticScanner.Params.row_elevations: " + std::to_string(row_elevations.size()) +
          " entries for lines = " + std::to_string(lines));
    }
    for (size_t r = 0; r < row_elevations.size(); ++r) {
      const double e = row_elevations[r].degrees();
      if (!(e >= -90.0 && e <= 90.0) ||
          (r > 0 && !(row_elevations[r].radians() > row_elevations[r - 1].radians()))) {
        return Status::InvalidArgument("SyntheticScanner.Params.row_elevations[" +
                                       std::to_string(r) +
                                       "]: must lie in [-90, 90] deg and rise with the row");
      }
    }
  }
  return Status::Ok();
}

std::vector<Angle> Hdl64eElevations() {
  std::vector<Angle> rows;
  for (int i = 0; i < 32; ++i) rows.push_back(Degrees(-24.33 + 0.5 * i));      // lower block
  for (int i = 0; i < 32; ++i) rows.push_back(Degrees(2.0 - (31 - i) / 3.0));  // upper block
  return rows;
}

SyntheticScanner::Params SyntheticScanner::Params::Hdl64e() {
  Params p;
  p.geometry = Geometry::kSpinningLidar;
  p.row_elevations = Hdl64eElevations();
  p.lines = static_cast<int>(p.row_elevations.size());
  p.points_per_line = 2048;
  p.horizontal_fov = Degrees(360);
  p.min_elevation = p.row_elevations.front();
  p.max_elevation = p.row_elevations.back();
  p.range_noise_sigma_m = 0.02;
  p.max_range_m = 120.0;
  return p;
}

SyntheticScanner::Params SyntheticScanner::Params::DepthCamera() {
  Params p;
  p.geometry = Geometry::kPinholeCamera;
  p.points_per_line = 640;
  p.lines = 480;
  p.horizontal_fov = Radians(2.0 * std::atan(320.0 / 525.0));
  p.range_noise_sigma_m = 0.002;
  p.range_noise_per_m = 0.005;
  p.max_range_m = 4.5;
  p.dropout_probability = 0.02;
  p.mixed_pixel_max_share = 0.5;
  return p;
}

SyntheticScanner::SyntheticScanner(const Params& params) : params_(params) {
  const int cols = std::max(params_.points_per_line, 0);
  const int rows = std::max(params_.lines, 0);
  if (params_.geometry == Geometry::kPinholeCamera) {
    // Image-plane offsets at unit depth: col_sin_ holds y, row_sin_ z (cos unused).
    const double f = 0.5 * cols / std::tan(0.5 * params_.horizontal_fov.radians());
    for (int c = 0; c < cols; ++c) col_sin_.push_back((c + 0.5 - 0.5 * cols) / f);
    for (int r = 0; r < rows; ++r) row_sin_.push_back((r + 0.5 - 0.5 * rows) / f);
    col_cos_.assign(cols, 1.0);
    row_cos_.assign(rows, 1.0);
    return;
  }
  const double half_fov = 0.5 * params_.horizontal_fov.radians();
  const bool spinning = params_.geometry == Geometry::kSpinningLidar;
  for (int c = 0; c < cols; ++c) {
    const double phi = spinning ? -half_fov + (c + 0.5) * 2.0 * half_fov / cols
                                : Lerp(-half_fov, half_fov, c, cols);
    col_cos_.push_back(std::cos(phi));
    col_sin_.push_back(std::sin(phi));
  }
  const bool table = params_.row_elevations.size() == static_cast<size_t>(rows);
  for (int r = 0; r < rows; ++r) {
    const double e =
        table ? params_.row_elevations[r].radians()
              : Lerp(params_.min_elevation.radians(), params_.max_elevation.radians(), r, rows);
    row_cos_.push_back(std::cos(e));
    row_sin_.push_back(std::sin(e));
  }
}

Eigen::Vector3d SyntheticScanner::RayDirection(int row, int col) const {
  const double ce = row_cos_[row], se = row_sin_[row];
  const double cp = col_cos_[col], sp = col_sin_[col];
  if (params_.geometry == Geometry::kPinholeCamera) {
    return Eigen::Vector3d(1.0, col_sin_[col], row_sin_[row]).normalized();
  }
  if (params_.geometry == Geometry::kNoddingLine) {
    // Fan direction (cos b, sin b, 0) turned about y so that its x axis rises by e.
    return Eigen::Vector3d(cp * ce, sp, cp * se);
  }
  return Eigen::Vector3d(ce * cp, ce * sp, se);
}

Result<SyntheticScan> SyntheticScanner::Capture(const SyntheticScene& scene,
                                                const Pose& scanner_pose, uint64_t seed) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_ASSIGN_OR_RETURN(const CompiledScene compiled, Compile(scene));
  if (!scanner_pose.position.allFinite() || !scanner_pose.orientation.coeffs().allFinite() ||
      scanner_pose.orientation.norm() < 1e-9) {
    return Status::InvalidArgument("scanner_pose: not finite or zero quaternion");
  }
  const Eigen::Vector3d o = scanner_pose.position;
  const double floor_z = scene.floor.HeightAt(o.x(), o.y());
  if (!(o.z() > floor_z)) {
    return Status::InvalidArgument("scanner_pose.position: z = " + std::to_string(o.z()) +
                                   " is not above the floor (" + std::to_string(floor_z) + ")");
  }
  const Eigen::Matrix3d world_from_scanner =
      scanner_pose.orientation.normalized().toRotationMatrix();

  const int width = params_.points_per_line;
  const int height = params_.lines;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  SyntheticScan out;
  silhouette::Scan& scan = out.scan;
  scan.width = width;
  scan.height = height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  scan.points.assign(n, Eigen::Vector3f(nan, nan, nan));
  scan.valid.assign(n, 0);
  scan.pose = scanner_pose;
  out.kind.assign(n, SurfaceKind::kNone);
  out.instance.assign(n, 0);
  out.normal.assign(n, Eigen::Vector3f::Zero());
  out.instance_class.push_back("");
  for (const SceneObject& obj : scene.objects) out.instance_class.push_back(obj.class_name);
  for (int k = 0; k < compiled.external_objects; ++k) {
    out.instance_class.push_back(scene.external->class_name(k));
  }

  // One uniform and one normal draw per cell in row-major order, hit or not, so a
  // cell's noise depends only on the seed and its index.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool mixing = params_.mixed_pixel_max_share > 0.0;
  // For mixed pixels: every cell's true range (NaN: no surface; dropped returns keep
  // theirs, the surface is still there) and its unit noise draw.
  std::vector<double> true_range(mixing ? n : 0, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> unit_noise(mixing ? n : 0, 0.0);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const double u = uniform(rng);
      const double g = gauss(rng);
      const Eigen::Vector3d dir = RayDirection(row, col);
      const Ray ray{o, world_from_scanner * dir};
      const Hit hit = CastRay(ray, compiled, params_.max_range_m);
      if (hit.bad_external) {
        return Status::Internal("scene.external: Intersect() broke its contract at cell (" +
                                std::to_string(row) + ", " + std::to_string(col) +
                                "): object index, distance or normal out of range");
      }
      const size_t i = static_cast<size_t>(row) * width + col;
      if (mixing && hit.kind != SurfaceKind::kNone) {
        true_range[i] = hit.t;
        unit_noise[i] = g;
      }
      if (hit.kind == SurfaceKind::kNone || u < params_.dropout_probability) continue;
      const double sigma = params_.range_noise_sigma_m + params_.range_noise_per_m * hit.t;
      const double range = std::max(hit.t + sigma * g, 1e-3);
      scan.points[i] = (dir * range).cast<float>();
      scan.valid[i] = 1;
      out.kind[i] = hit.kind;
      out.instance[i] = hit.instance;
      out.normal[i] = SurfaceNormal(compiled, hit, ray, o + hit.t * ray.d).cast<float>();
    }
  }
  if (mixing) MixEdgeRanges(true_range, unit_noise, seed, out);
  return out;
}

void SyntheticScanner::MixEdgeRanges(const std::vector<double>& true_range,
                                     const std::vector<double>& unit_noise, uint64_t seed,
                                     SyntheticScan& out) const {
  const int width = params_.points_per_line;
  const int height = params_.lines;
  // Its own stream, one draw per cell: the other draws stay those of an unmixed scan.
  std::mt19937_64 rng(seed ^ 0x6D69786564ull);
  std::uniform_real_distribution<double> share(0.0, params_.mixed_pixel_max_share);
  silhouette::Scan& scan = out.scan;
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const size_t i = static_cast<size_t>(row) * width + col;
      const double w = share(rng);
      if (!scan.valid[i]) continue;
      const double t = true_range[i];
      // An edge along an axis: one neighbour's jump exceeds the minimum and is more than
      // three times the other's. A grazing surface (a far floor) has large but nearly
      // equal jumps to both sides: its footprint averages out to the centre range.
      double other = t, jump = params_.mixed_pixel_min_jump_m;
      for (int axis = 0; axis < 2; ++axis) {
        const int r0 = axis == 0 ? row - 1 : row, c0 = axis == 0 ? col : col - 1;
        const int r1 = axis == 0 ? row + 1 : row, c1 = axis == 0 ? col : col + 1;
        if (r0 < 0 || c0 < 0 || r1 >= height || c1 >= width) continue;
        const double t0 = true_range[static_cast<size_t>(r0) * width + c0];
        const double t1 = true_range[static_cast<size_t>(r1) * width + c1];
        if (!std::isfinite(t0) || !std::isfinite(t1)) continue;
        const double j0 = std::abs(t0 - t), j1 = std::abs(t1 - t);
        const double big = std::max(j0, j1);
        if (big > jump && big > 3.0 * std::min(j0, j1)) {
          jump = big;
          other = j0 > j1 ? t0 : t1;
        }
      }
      if (other == t) continue;  // no edge here
      const double mixed = t + w * (other - t);
      const double sigma = params_.range_noise_sigma_m + params_.range_noise_per_m * mixed;
      const double range = std::max(mixed + sigma * unit_noise[i], 1e-3);
      scan.points[i] = (RayDirection(row, col) * range).cast<float>();
    }
  }
}

}  // namespace silhouette
