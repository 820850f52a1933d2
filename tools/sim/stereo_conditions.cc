#include "tools/sim/stereo_conditions.h"

#include <cmath>

namespace silhouette::sim {

Result<StereoConditions> StereoConditions::Step(StereoCondition condition, int step) {
  const int steps = condition == StereoCondition::kBase ? 1 : kStereoConditionSteps;
  if (step < 0 || step >= steps) {
    return Status::InvalidArgument("step: " + std::to_string(step) + " out of [0, " +
                                   std::to_string(steps) + ") for condition " +
                                   StereoConditionName(condition));
  }
  StereoConditions c;
  c.condition = condition;
  c.step = step;
  const double k = step;
  const double last = kStereoConditionSteps - 1;
  switch (condition) {
    case StereoCondition::kBase:
      break;
    case StereoCondition::kIllumination:
      c.light_factor = (100.0 + 200.0 * k / last) / 300.0;
      break;
    case StereoCondition::kOcclusion:
      c.occlusion_fraction = 0.02 * (k + 1);
      break;
    case StereoCondition::kScale:
      c.scale = 0.5 * std::pow(4.0, k / last);
      break;
    case StereoCondition::kRoll:
      c.roll = Degrees(-180.0 + 36.0 * k);
      break;
    case StereoCondition::kYaw:
      c.yaw = Degrees(-30.0 + 60.0 * k / last);
      break;
    case StereoCondition::kWideLight:
      c.light_factor = 30.0 * std::pow(1000.0 / 30.0, k / last) / 300.0;
      break;
    case StereoCondition::kHeavyOcclusion:
      c.occlusion_fraction = 0.22 + 0.02 * k;
      break;
    case StereoCondition::kSmall:
      c.scale = 0.5 * std::pow(0.4, k / last);
      break;
    case StereoCondition::kClose:
      c.scale = 2.0 * std::pow(2.0, k / last);
      break;
  }
  return c;
}

std::vector<StereoConditions> StereoConditions::Steps(StereoCondition condition) {
  std::vector<StereoConditions> out;
  const int steps = condition == StereoCondition::kBase ? 1 : kStereoConditionSteps;
  for (int k = 0; k < steps; ++k) out.push_back(*Step(condition, k));
  return out;
}

std::vector<StereoCondition> ThesisStereoConditions() {
  return {StereoCondition::kIllumination, StereoCondition::kOcclusion, StereoCondition::kScale,
          StereoCondition::kRoll, StereoCondition::kYaw};
}

std::vector<StereoCondition> ExtendedStereoConditions() {
  return {StereoCondition::kWideLight, StereoCondition::kHeavyOcclusion, StereoCondition::kSmall,
          StereoCondition::kClose};
}

std::string StereoConditionName(StereoCondition condition) {
  switch (condition) {
    case StereoCondition::kBase:
      return "base";
    case StereoCondition::kIllumination:
      return "illumination";
    case StereoCondition::kOcclusion:
      return "occlusion";
    case StereoCondition::kScale:
      return "scale";
    case StereoCondition::kRoll:
      return "roll";
    case StereoCondition::kYaw:
      return "yaw";
    case StereoCondition::kWideLight:
      return "wide_light";
    case StereoCondition::kHeavyOcclusion:
      return "heavy_occlusion";
    case StereoCondition::kSmall:
      return "small";
    case StereoCondition::kClose:
      return "close";
  }
  return "unknown";
}

namespace {
// Every condition, in enum order.
std::vector<StereoCondition> AllStereoConditions() {
  std::vector<StereoCondition> all = {StereoCondition::kBase};
  for (StereoCondition c : ThesisStereoConditions()) all.push_back(c);
  for (StereoCondition c : ExtendedStereoConditions()) all.push_back(c);
  return all;
}
}  // namespace

std::string StereoConditionNames() {
  const std::vector<StereoCondition> all = AllStereoConditions();
  std::string out;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i > 0) out += i + 1 == all.size() ? " or " : ", ";
    out += StereoConditionName(all[i]);
  }
  return out;
}

Result<StereoCondition> ParseStereoCondition(const std::string& name) {
  for (StereoCondition c : AllStereoConditions()) {
    if (StereoConditionName(c) == name) return c;
  }
  return Status::InvalidArgument("condition: unknown \"" + name + "\" (" + StereoConditionNames() +
                                 ")");
}

}  // namespace silhouette::sim
