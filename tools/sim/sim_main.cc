// silhouette-sim: writes generated laser scans (the analytic 3DLS model of
// silhouette/synth) for demos, fixtures and evaluation. `demo`: the analytic demo rooms;
// `scene`: rooms of real CAD meshes (tools/sim/scene_command.h); `stereo`: rendered
// stereo pairs of flat-painted meshes (tools/sim/stereo_command.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/synth/demo_scenes.h"
#include "tools/sim/scene_command.h"
#include "tools/sim/stereo_command.h"

int main(int argc, char** argv) {
  using namespace silhouette;
  CLI::App app{"silhouette-sim: generated 3D laser scans and stereo pairs"};
  app.require_subcommand(1);
  auto* demo = app.add_subcommand("demo", "Scan a demo room (a person and distractors)");
  int index = 0, points_per_line = 361, lines = 500;
  uint64_t seed = 7;
  double noise = 0.01;
  std::string out;
  bool write_indices = false;
  demo->add_option("--index", index, "Scene index (with the seed, fixes the scene)")
      ->capture_default_str();
  demo->add_option("--seed", seed, "Random seed")->capture_default_str();
  demo->add_option("--points-per-line", points_per_line, "181, 361 or 721")->capture_default_str();
  demo->add_option("--lines", lines, "250 or 500")->capture_default_str();
  demo->add_option("--noise", noise, "Range noise sigma in metres")->capture_default_str();
  demo->add_option("--out", out, "Output .pcd or .3d file")->required();
  demo->add_flag("--indices", write_indices, "Also write OUT.indices: the person's point indices");
  CLI::App* scene_command = sim::AddSceneCommand(app);
  CLI::App* stereo_command = sim::AddStereoCommand(app);
  CLI11_PARSE(app, argc, argv);
  if (scene_command->parsed()) return sim::RunSceneCommand();
  if (stereo_command->parsed()) return sim::RunStereoCommand();

  SyntheticScanner::Params params;
  params.points_per_line = points_per_line;
  params.lines = lines;
  params.range_noise_sigma_m = noise;
  const DemoScene scene = MakeDemoScene(index, seed);
  const SyntheticScanner scanner(params);
  Result<SyntheticScan> scan = scanner.Capture(scene.scene, scene.scanner_pose, seed + index);
  if (!scan.ok()) {
    std::cerr << "error: " << scan.status().ToString() << "\n";
    return 1;
  }
  const bool is_3d = out.size() > 3 && out.substr(out.size() - 3) == ".3d";
  Status written = is_3d ? Write3dtk(scan->scan, out) : WritePcdBinary(scan->scan, out);
  if (!written.ok()) {
    std::cerr << "error: " << written.ToString() << "\n";
    return 1;
  }
  int marked = 0;
  if (write_indices) {
    std::ofstream idx(out + ".indices");
    for (int i = 0; i < scan->scan.size(); ++i) {
      if (scan->scan.IsValid(i) && scan->instance[i] == scene.person_instance) {
        idx << i << "\n";
        ++marked;
      }
    }
  }
  std::printf(
      "wrote %s: %dx%d, %d valid points%s\n", out.c_str(), scan->scan.width, scan->scan.height,
      scan->scan.CountValid(),
      write_indices ? (", " + std::to_string(marked) + " person points in .indices").c_str() : "");
  return 0;
}
