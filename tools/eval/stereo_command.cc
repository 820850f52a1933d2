#include "tools/eval/stereo_command.h"

#include <algorithm>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "tools/eval/report_output.h"
#include "tools/eval/stereo_evaluation.h"
#include "tools/eval/stereo_middlebury.h"
#include "tools/sim/command_support.h"

namespace silhouette::eval {
namespace {

// Filled by CLI11 when the subcommand is parsed.
struct StereoFlags {
  StereoEvalOptions rendered;
  MiddleburyOptions middlebury;
  bool no_rendered = false;
  bool no_middlebury = false;
  std::string output;
};

StereoFlags& Flags() {
  static StereoFlags flags;
  return flags;
}

}  // namespace

CLI::App* AddStereoCommand(CLI::App& app) {
  StereoFlags& f = Flags();
  StereoEvalOptions& o = f.rendered;
  o.data_dir = sim::DefaultSharedDataDir();
  o.threads = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* cmd = app.add_subcommand(
      "stereo",
      "Stereo pairs of non-textured objects (Byeon 2010): Table 4.1 on rendered pairs for the "
      "thesis's rule, the fused rule and shape context; 3D scale on Middlebury");
  cmd->add_option("--data", o.data_dir,
                  "Shared data folder (default: $SILHOUETTE_SHARED_DATA or the build's)")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--split", o.split,
                  "Object set and rooms: development (decide on it) or test (report only)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, sim::StereoSplit>{{"development", sim::StereoSplit::kDevelopment},
                                                  {"dev", sim::StereoSplit::kDevelopment},
                                                  {"test", sim::StereoSplit::kTest}},
          CLI::ignore_case));
  cmd->add_option("--object", o.objects, "Only these objects (repeatable; default all 11)");
  cmd->add_option("--condition", o.conditions,
                  "Only these conditions (repeatable): illumination occlusion scale roll yaw (the "
                  "thesis's, the default), wide_light heavy_occlusion small close (beyond it)");
  cmd->add_option("--train-pairs", o.train_pairs, "Labelled training pairs per object")
      ->capture_default_str();
  cmd->add_option("--pairs-per-step", o.pairs_per_step, "Test rooms per condition step")
      ->capture_default_str();
  cmd->add_option("--steps", o.steps, "Steps per condition (1-10, spread over the 10)")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.seed, "Seeds every room")->capture_default_str();
  cmd->add_flag("--no-rendered", f.no_rendered, "Skip the rendered pairs (Table 4.1)");
  cmd->add_flag("--no-middlebury", f.no_middlebury, "Skip the Middlebury 3D-scale check");
  cmd->add_option("--output", f.output, "Also write the markdown to this file");
  cmd->add_option("--fit-rooms", o.fit_rooms,
                  "Also fit the fused rule's weights on this many validation rooms per test step")
      ->capture_default_str();
  cmd->add_option("--negatives", o.negatives_per_object,
                  "Rooms per object shown without it (right answer: none)")
      ->capture_default_str();
  cmd->add_option("--write-fit", o.write_fit,
                  "With --fit-rooms: write the fit as the fused rule's defaults header "
                  "(silhouette/stereo/recognise/fused_rule_fit.h)");
  cmd->add_option("--candidates-csv", o.candidates_csv,
                  "Write the fused rule's candidates of every test pair to this CSV file");
  return cmd;
}

int RunStereoCommand() {
  StereoFlags& f = Flags();
  f.middlebury.data_dir = f.rendered.data_dir;
  std::ostringstream md;
  md << "## Stereo pipeline (Byeon 2010)\n\n";
  if (!f.no_rendered) {
    Result<StereoEvalReport> report = RunStereoEvaluation(f.rendered, &std::cerr);
    if (!report.ok()) {
      std::cerr << "error: " << report.status().ToString() << "\n";
      return 1;
    }
    md << FormatStereoMarkdown(*report, f.rendered) << "\n";
  }
  if (!f.no_middlebury) {
    Result<std::vector<MiddleburyObject>> middlebury = RunMiddleburyScale(f.middlebury);
    if (middlebury.ok()) {
      md << FormatMiddleburyMarkdown(*middlebury, f.middlebury) << "\n";
    } else if (middlebury.status().code() == StatusCode::kNotFound) {
      md << "Middlebury rows left out: " << middlebury.status().message() << "\n\n";
    } else {
      std::cerr << "error: " << middlebury.status().ToString() << "\n";
      return 1;
    }
  }
  return PrintReport(md.str(), f.output, std::cout, std::cerr) ? 0 : 1;
}

}  // namespace silhouette::eval
