#include "tools/sim/stereo_command.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tools/sim/command_support.h"
#include "tools/sim/stereo_scenes.h"

namespace silhouette::sim {
namespace {

struct Options {
  std::string object;
  std::string condition = "base";
  int step = 0;
  uint64_t seed = 1;
  std::string out;
  double baseline = 0.12;
  double focal = 525.0;
  double noise = 2.0;
  int threads = 1;
  bool without_object = false;
  std::string data;
};

Options& Opts() {
  static Options options;
  return options;
}

std::string ObjectNames() {
  std::string names;
  for (const StereoObject& o : StereoObjects()) names += (names.empty() ? "" : ", ") + o.name;
  return names;
}

Status WriteImage(const std::string& path, const cv::Mat& image) {
  try {
    if (!cv::imwrite(path, image)) return Status::Internal(path + ": cannot write");
  } catch (const cv::Exception& e) {
    return Status::Internal(path + ": " + e.what());
  }
  return Status::Ok();
}

Status WriteTruth(const StereoSample& s, const std::string& path) {
  try {
    cv::FileStorage out(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!out.isOpened()) return Status::Internal(path + ": cannot open for writing");
    out << "object" << s.object_name << "class" << s.class_name << "model" << s.model_id;
    out << "condition" << StereoConditionName(s.conditions.condition) << "step"
        << s.conditions.step;
    out << "light_factor" << s.conditions.light_factor << "scale" << s.conditions.scale;
    out << "roll_deg" << s.conditions.roll.degrees() << "yaw_deg" << s.conditions.yaw.degrees();
    out << "occlusion_target" << s.conditions.occlusion_fraction;
    out << "occlusion_measured" << s.occlusion_fraction;
    out << "true_scale_m" << s.true_scale_m << "base_distance_m" << s.base_distance_m;
    out << "distance_m" << s.distance_m << "target_pixels" << s.target_pixels;
    out << "target_clipped" << static_cast<int>(s.target_clipped);
  } catch (const cv::Exception& e) {
    return Status::Internal(path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace

CLI::App* AddStereoCommand(CLI::App& app) {
  Options& o = Opts();
  o.data = DefaultSharedDataDir();
  CLI::App* cmd = app.add_subcommand(
      "stereo", "Render a stereo pair of a flat-painted object under one evaluation condition");
  cmd->add_option("--object", o.object, "One of: " + ObjectNames())->required();
  cmd->add_option("--condition", o.condition, StereoConditionNames())->capture_default_str();
  cmd->add_option("--step", o.step, "Step of the condition, 0..9")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Random seed (fixes the room and clutter)")
      ->capture_default_str();
  cmd->add_option("--out", o.out, "Output folder (created)")->required();
  cmd->add_option("--baseline", o.baseline, "Stereo baseline in metres")->capture_default_str();
  cmd->add_option("--focal", o.focal, "Focal length fx = fy in pixels")->capture_default_str();
  cmd->add_option("--noise", o.noise, "Sensor noise sigma in grey levels")->capture_default_str();
  cmd->add_option("--threads", o.threads, "Render threads (0 = every core)")->capture_default_str();
  cmd->add_flag("--without-object", o.without_object,
                "Render the object's room with the object left out (an object-free pair; its "
                "mask is empty)");
  cmd->add_option("--data", o.data,
                  "Shared data folder with meshes_sweethome3d/ and meshes_robot/ "
                  "(default: $SILHOUETTE_SHARED_DATA or the build's)")
      ->capture_default_str();
  return cmd;
}

int RunStereoCommand() {
  const Options& o = Opts();
  const StereoObject* object = FindStereoObject(o.object);
  if (object == nullptr) {
    return FailWith(
        Status::InvalidArgument("--object: unknown \"" + o.object + "\" (" + ObjectNames() + ")"));
  }
  Result<StereoCondition> condition = ParseStereoCondition(o.condition);
  if (!condition.ok()) return FailWith(condition.status());
  Result<StereoConditions> conditions = StereoConditions::Step(*condition, o.step);
  if (!conditions.ok()) return FailWith(conditions.status());
  StereoRenderer::Params rp;
  rp.baseline_m = o.baseline;
  rp.focal_px = o.focal;
  rp.noise_sigma = o.noise;
  rp.threads = o.threads;
  if (Status st = rp.Validate(); !st.ok()) return FailWith(st);
  Result<MeshCatalog> catalog = MeshCatalog::LoadSharedData(o.data);
  if (!catalog.ok()) return FailWith(catalog.status());

  StereoSceneParams scene;
  scene.omit_object = o.without_object;
  Result<StereoSample> sample =
      MakeStereoSample(*object, *conditions, *catalog, StereoRenderer(rp), o.seed, scene);
  if (!sample.ok()) return FailWith(sample.status());

  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return FailWith(Status::Internal(o.out + ": cannot create: " + ec.message()));
  const std::string dir = o.out + "/";
  cv::Mat disparity16;
  sample->frame.left_disparity.convertTo(disparity16, CV_16UC1, 256.0);
  for (const auto& [name, image] : {std::pair<std::string, cv::Mat>{"left.png", sample->frame.left},
                                    {"right.png", sample->frame.right},
                                    {"mask.png", sample->frame.left_mask},
                                    {"disparity.png", disparity16}}) {
    if (Status st = WriteImage(dir + name, image); !st.ok()) return FailWith(st);
  }
  if (Status st = WriteOpenCvStereoCalibration(sample->frame.calibration, dir + "calibration.yml");
      !st.ok()) {
    return FailWith(st);
  }
  if (Status st = WriteTruth(*sample, dir + "truth.yml"); !st.ok()) return FailWith(st);
  std::printf(
      "wrote %s{left,right,mask,disparity}.png, calibration.yml, truth.yml: %s (%s) %s step %d; "
      "distance %.3f m (base %.3f), true scale %.4f m, %d object pixels%s, occlusion %.3f; "
      "Embree build %.1f ms, render %.1f ms per pair\n",
      dir.c_str(), sample->object_name.c_str(), sample->model_id.c_str(),
      StereoConditionName(*condition).c_str(), o.step, sample->distance_m, sample->base_distance_m,
      sample->true_scale_m, sample->target_pixels,
      sample->target_clipped ? " (clipped by the border)" : "", sample->occlusion_fraction,
      1e3 * sample->build_seconds, 1e3 * sample->frame.render_seconds);
  return 0;
}

}  // namespace silhouette::sim
