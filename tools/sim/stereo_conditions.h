// The test conditions of the stereo evaluation (Byeon 2010 sec. 4.1, ../shared/REFERENCE.md D.5):
// illumination 100-300 lux, occlusion up to 20 %, scale 0.5x-2x, roll -180..180 deg and
// yaw -30..30 deg, each in 10 steps. One condition varies at a time; the others stay at
// the base values (factor 1, no occluder, scale 1, roll 0, yaw 0).
//
// Steps (ours: the thesis gives the ranges, not the steps), k = 0..9:
//   illumination  lux = 100 + 200 k / 9, light factor lux / 300 (the 300 lux base is
//                 the brightest: darker rooms scale the whole light, ambient included)
//   occlusion     fraction of the object's left-image pixels hidden = 0.02 (k + 1)
//   scale         0.5 * 4^(k / 9) (geometric: equal ratios between steps), the rig at
//                 base distance / scale
//   roll          -180 + 36 k deg (the full turn in equal steps; +180 would repeat -180)
//   yaw           -30 + 60 k / 9 deg
// Beyond the thesis (ours, the ranges a robot meets; not in its Table 4.1):
//   wide_light    lux = 30 (1000 / 30)^(k / 9) (geometric, 30 to 1000 lux), light factor
//                 lux / 300 (above 1: brighter than the training, colours clip at 255)
//   heavy_occlusion  fraction hidden = 0.22 + 0.02 k (22 % to 40 %)
//   small         scale 0.5 * 0.4^(k / 9) (0.5x to 0.2x: an object of ~210 px at base
//                 distance down to ~40 px)
//   close         scale 2 * 2^(k / 9) (2x to 4x), the rig no nearer than a disparity of
//                 half the image width at the object's base centre
//                 (StereoSceneParams::max_disparity_width_fraction); a
//                 large object then runs out of the image, as when a robot comes close
// Values; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"

namespace silhouette::sim {

enum class StereoCondition {
  kBase,
  kIllumination,
  kOcclusion,
  kScale,
  kRoll,
  kYaw,
  kWideLight,
  kHeavyOcclusion,
  kSmall,
  kClose,
};

inline constexpr int kStereoConditionSteps = 10;

struct StereoConditions {
  StereoCondition condition = StereoCondition::kBase;
  int step = 0;
  // Scales the light (ambient and directional): 1 = 300 lux.
  double light_factor = 1.0;
  // Share of the object's left-image pixels an occluder in front hides (0: none).
  double occlusion_fraction = 0.0;
  // Apparent size: the rig stands at base distance / scale.
  double scale = 1.0;
  // The rig turned about its forward (viewing) axis; positive turns the camera
  // clockwise as seen from behind it, so the image content turns counter-clockwise.
  Angle roll;
  // The object turned about the vertical axis through its base centre; positive turns
  // its front to the camera's left.
  Angle yaw;

  // Step `step` (0..9) of `condition` (kBase: the base values, step 0 only).
  // InvalidArgument for a step out of range.
  static Result<StereoConditions> Step(StereoCondition condition, int step);
  // The 10 steps of `condition` in order (the single base step for kBase).
  static std::vector<StereoConditions> Steps(StereoCondition condition);
};

// The five conditions of the thesis in the order it lists them (sec. 4.1; ../shared/REFERENCE.md
// D.5 names them A-E in this order).
std::vector<StereoCondition> ThesisStereoConditions();
// The four conditions beyond the thesis (file comment), in that order.
std::vector<StereoCondition> ExtendedStereoConditions();

// "base", "illumination", "occlusion", "scale", "roll", "yaw", "wide_light",
// "heavy_occlusion", "small", "close".
std::string StereoConditionName(StereoCondition condition);
// Every condition's name in enum order, "base, illumination, ... or close" (for help
// texts and errors).
std::string StereoConditionNames();
// The inverse; InvalidArgument naming the known names.
Result<StereoCondition> ParseStereoCondition(const std::string& name);

}  // namespace silhouette::sim
