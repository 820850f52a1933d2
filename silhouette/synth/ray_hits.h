// Ray intersections with the synthetic scanner's primitives, internal to
// synthetic_scanner.cc (a header only to keep that file small). Each Hit* returns the
// nearest ray parameter t > kMinT at which the ray meets the surface, else kInf.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette::internal {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Hits closer than this to the ray origin are ignored (the scanner's own housing).
constexpr double kMinT = 1e-9;
constexpr double kTiny = 1e-12;

struct Ray {
  Eigen::Vector3d o;
  Eigen::Vector3d d;  // unit
};

// Nearest t > kMinT at which the ray meets the sphere (c, r), else kInf. From inside,
// the exit point.
inline double HitSphere(const Ray& ray, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d oc = ray.o - c;
  const double b = oc.dot(ray.d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0.0) return kInf;
  const double s = std::sqrt(disc);
  if (-b - s > kMinT) return -b - s;
  if (-b + s > kMinT) return -b + s;
  return kInf;
}

// A capsule with its axis precomputed.
struct CompiledCapsule {
  Eigen::Vector3d a, b, u;  // u: unit axis a -> b
  double length, radius;
};

// The first entry into the infinite cylinder around the axis is the capsule's hit when
// it falls between the end discs; otherwise the ray can only meet the end sphere on the
// side it entered from (the discs lie inside the end spheres).
inline double HitCapsule(const Ray& ray, const CompiledCapsule& c) {
  const Eigen::Vector3d oa = ray.o - c.a;
  const double du = ray.d.dot(c.u);
  const double ou = oa.dot(c.u);
  const double qa = 1.0 - du * du;
  const double qb = oa.dot(ray.d) - ou * du;
  const double qc = oa.squaredNorm() - ou * ou - c.radius * c.radius;
  if (qa < kTiny || qc < 0.0) {  // along the axis, or starting inside the cylinder
    return std::min(HitSphere(ray, c.a, c.radius), HitSphere(ray, c.b, c.radius));
  }
  const double disc = qb * qb - qa * qc;
  if (disc < 0.0) return kInf;
  const double t = (-qb - std::sqrt(disc)) / qa;
  if (t <= kMinT) return kInf;
  const double s = ou + t * du;
  if (s >= 0.0 && s <= c.length) return t;
  return HitSphere(ray, s < 0.0 ? c.a : c.b, c.radius);
}

inline double HitVerticalCylinder(const Ray& ray, const VerticalCylinder& c) {
  const double ox = ray.o.x() - c.base_center.x();
  const double oy = ray.o.y() - c.base_center.y();
  const double z0 = c.base_center.z();
  const double z1 = z0 + c.height_m;
  const double r2 = c.radius_m * c.radius_m;
  double best = kInf;
  const double a = ray.d.x() * ray.d.x() + ray.d.y() * ray.d.y();
  if (a > kTiny) {
    const double b = ox * ray.d.x() + oy * ray.d.y();
    const double disc = b * b - a * (ox * ox + oy * oy - r2);
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = ray.o.z() + t * ray.d.z();
      if (t > kMinT && z >= z0 && z <= z1) best = t;
    }
  }
  if (std::abs(ray.d.z()) > kTiny) {
    for (double zc : {z0, z1}) {
      const double t = (zc - ray.o.z()) / ray.d.z();
      if (t <= kMinT || t >= best) continue;
      const double x = ox + t * ray.d.x();
      const double y = oy + t * ray.d.y();
      if (x * x + y * y <= r2) best = t;
    }
  }
  return best;
}

struct CompiledBox {
  Eigen::Vector3d center, half;
  Eigen::Matrix3d box_from_world;
};

// Slab method in the box frame.
inline double HitBox(const Ray& ray, const CompiledBox& b) {
  const Eigen::Vector3d o = b.box_from_world * (ray.o - b.center);
  const Eigen::Vector3d d = b.box_from_world * ray.d;
  double t_near = -kInf, t_far = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < kTiny) {
      if (std::abs(o[i]) > b.half[i]) return kInf;
      continue;
    }
    double t1 = (-b.half[i] - o[i]) / d[i];
    double t2 = (b.half[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_far < t_near || t_far <= kMinT) return kInf;
  return t_near > kMinT ? t_near : t_far;
}

using CompiledPart = std::variant<Sphere, CompiledCapsule, VerticalCylinder, CompiledBox>;

inline double HitPart(const Ray& ray, const CompiledPart& part) {
  switch (part.index()) {
    case 0: {
      const Sphere& s = std::get<0>(part);
      return HitSphere(ray, s.center, s.radius_m);
    }
    case 1:
      return HitCapsule(ray, std::get<1>(part));
    case 2:
      return HitVerticalCylinder(ray, std::get<2>(part));
    default:
      return HitBox(ray, std::get<3>(part));
  }
}

}  // namespace silhouette::internal
