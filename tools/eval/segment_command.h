// `silhouette-eval segment`: the segmentation cascade on real scan files, written as
// pictures and a markdown table (tools/eval/real_scan_segmentation.h).
#pragma once

#include <CLI/CLI.hpp>

namespace silhouette::eval {

// Registers the subcommand on `app`; RunSegmentCommand() runs it when it was parsed.
CLI::App* AddSegmentCommand(CLI::App& app);
// Exit code: 0 when every scan was segmented, its picture and the --output table
// written; 1 otherwise (messages on stderr).
int RunSegmentCommand();

}  // namespace silhouette::eval
