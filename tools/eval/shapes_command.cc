#include "tools/eval/shapes_command.h"

#include <iostream>
#include <opencv2/core.hpp>
#include <thread>

#include "tools/eval/report_output.h"
#include "tools/eval/shapes_evaluation.h"

namespace silhouette::eval {
namespace {

// Filled by CLI11 when the subcommand is parsed.
struct ShapesFlags {
  ShapesOptions options;
  std::string output;
};

ShapesFlags& Flags() {
  static ShapesFlags flags;
  return flags;
}

}  // namespace

CLI::App* AddShapesCommand(CLI::App& app) {
  ShapesFlags& f = Flags();
  f.options.threads = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* cmd = app.add_subcommand(
      "shapes", "MPEG-7 CE-Shape-1: bull's-eye, leave-one-out 1-NN and 10-fold SVM per descriptor");
  cmd->add_option("--data", f.options.data_dir,
                  "Folder of <class>-<n>.gif files (e.g. ../shared/data/mpeg7_ce_shape1)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--classes", f.options.max_classes,
                  "Use only the first N classes in sorted order (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--shape-context-queries-per-class", f.options.shape_context_queries_per_class,
                  "Shape context queries per class, each ranked against all shapes (0: off; "
                  "20: every shape, ~2.5 h on 2 cores for MPEG-7; 1: ~7 min)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", f.options.threads, "Worker threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", f.options.seed, "Seeds the folds and the shape context queries")
      ->capture_default_str();
  cmd->add_option("--output", f.output, "Also write the markdown table to this file");
  return cmd;
}

int RunShapesCommand() {
  const ShapesFlags& f = Flags();
  // --threads is the parallelism: OpenCV's own pool would oversubscribe the cores.
  cv::setNumThreads(1);
  Result<ShapesReport> report = RunShapesEvaluation(f.options, &std::cerr);
  if (!report.ok()) {
    std::cerr << "error: " << report.status().ToString() << "\n";
    return 1;
  }
  const std::string markdown = FormatShapesMarkdown(*report, f.options);
  return PrintReport(markdown, f.output) ? 0 : 1;
}

}  // namespace silhouette::eval
