// An angle with its unit in the type (after depth_clustering's Radians), so that
// Params fields cannot be given degrees where radians are meant.
#pragma once

#include <numbers>

namespace silhouette {

class Angle {
 public:
  constexpr Angle() = default;
  static constexpr Angle FromRadians(double r) { return Angle(r); }
  static constexpr Angle FromDegrees(double d) { return Angle(d * std::numbers::pi / 180.0); }
  constexpr double radians() const { return rad_; }
  constexpr double degrees() const { return rad_ * 180.0 / std::numbers::pi; }
  constexpr bool operator==(const Angle&) const = default;

 private:
  constexpr explicit Angle(double r) : rad_(r) {}
  double rad_ = 0.0;
};

constexpr Angle Degrees(double d) { return Angle::FromDegrees(d); }
constexpr Angle Radians(double r) { return Angle::FromRadians(r); }

}  // namespace silhouette
