// silhouette-eval: evaluations on public data sets, one subcommand each (shapes: MPEG-7
// CE-Shape-1; range: generated mesh scans; range-scans: those scans as files; segment: real scans; stereo: stereo pairs). This file only dispatches; each subcommand lives in its own
// file.
#include <CLI/CLI.hpp>

#include "tools/eval/range_command.h"
#include "tools/eval/range_scans_command.h"
#include "tools/eval/segment_command.h"
#include "tools/eval/shapes_command.h"
#include "tools/eval/stereo_command.h"

int main(int argc, char** argv) {
  CLI::App app{"silhouette-eval: evaluations on public data sets"};
  app.require_subcommand(1);
  CLI::App* shapes = silhouette::eval::AddShapesCommand(app);
  CLI::App* range = silhouette::eval::AddRangeCommand(app);
  CLI::App* range_scans = silhouette::eval::AddRangeScansCommand(app);
  CLI::App* segment = silhouette::eval::AddSegmentCommand(app);
  CLI::App* stereo = silhouette::eval::AddStereoCommand(app);
  CLI11_PARSE(app, argc, argv);
  if (shapes->parsed()) return silhouette::eval::RunShapesCommand();
  if (range->parsed()) return silhouette::eval::RunRangeCommand();
  if (range_scans->parsed()) return silhouette::eval::RunRangeScansCommand();
  if (segment->parsed()) return silhouette::eval::RunSegmentCommand();
  if (stereo->parsed()) return silhouette::eval::RunStereoCommand();
  return 1;
}
