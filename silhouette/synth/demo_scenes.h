// Objects built from primitives (a standing person, a box, a cylinder, a chair) and the
// seeded demo scenes: a room with one person and a few distractors, scanned by the
// default SyntheticScanner. Tests and benchmarks use them as fixtures (training scans
// of a class "person" from MakeDemoTrainingScans()).
// Plain functions of their arguments: safe to call from many threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette {

inline constexpr char kDemoClassName[] = "person";

// Adds a person standing frontal with legs apart (the positive class of Stiene 2006
// sec. 5), feet on the floor at `xy`, facing `heading` (world yaw of the chest's
// normal), `height_m` tall: shoes (boxes), two spread legs and two arms held slightly
// off the body (capsules), a torso (box), neck (capsule) and head (sphere), all scaled
// from a 1.75 m figure. Returns the new instance id (index in scene.objects + 1).
int AddPerson(SyntheticScene& scene, const Eigen::Vector2d& xy, Angle heading,
              double height_m = 1.75, const std::string& class_name = kDemoClassName);

// Adds an upright box of `size_m` (x, y, z in its own frame) standing on the floor at
// `xy`, turned by `yaw`; its base sits at the lowest floor height under its corners so
// that no gap opens on a tilted floor. Returns the instance id.
int AddBox(SyntheticScene& scene, const Eigen::Vector3d& size_m, const Eigen::Vector2d& xy,
           Angle yaw, const std::string& class_name = "box");

// Adds a capped vertical cylinder standing on the floor at `xy`. Returns the instance id.
int AddCylinder(SyntheticScene& scene, double radius_m, double height_m, const Eigen::Vector2d& xy,
                const std::string& class_name = "cylinder");

// Adds a chair (four legs, seat at 0.45 m, backrest to 0.9 m) facing `yaw`.
// Returns the instance id.
int AddChair(SyntheticScene& scene, const Eigen::Vector2d& xy, Angle yaw,
             const std::string& class_name = "chair");

// A room (walls and ceiling) around a scanner at the origin facing +x, 0.5 m above a
// floor tilted by up to 2 deg with a few millimetres of undulation; one person 2-6 m
// ahead within +-35 deg of azimuth, random heading; 1-3 distractor boxes or cylinders
// that neither touch nor hide the person. The same (index, seed) gives the same scene.
struct DemoScene {
  SyntheticScene scene;
  Pose scanner_pose;
  int person_instance = 0;
};
DemoScene MakeDemoScene(int index, uint64_t seed);

// One demo scan for training: `marked` is 1 on the valid points of the person.
struct DemoTrainingScan {
  Scan scan;
  std::vector<uint8_t> marked;
  std::string class_name = kDemoClassName;
};

// Scans of MakeDemoScene(0..count-1, seed) with `params`. InvalidArgument for
// count < 0 or bad params.
Result<std::vector<DemoTrainingScan>> MakeDemoTrainingScans(
    int count, uint64_t seed, const SyntheticScanner::Params& params = {});

}  // namespace silhouette
