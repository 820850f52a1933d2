// `silhouette-eval range-scans`: writes the range evaluation's own generated scans
// (range_dataset.h: the same splits, streams, protocols and seeds) to files, so that they
// can be sent through the public API (the CLI, bench/) as a user would, and a class can
// be registered from them. Per scan NAME: NAME.pcd (binary, organized; the pose as
// VIEWPOINT, identity under the wild protocol), NAME.labels (one integer per point in the
// file's order: 1 on the person, 0 elsewhere; what `silhouette examples add --labels`
// reads) and one TSV line on stdout (name, person mesh, height, carrying, contact,
// ceiling, floor tilt, occluded share).
#pragma once

#include <CLI/CLI.hpp>

namespace silhouette::eval {

// Registers the subcommand on `app`; RunRangeScansCommand() runs it when it was parsed.
CLI::App* AddRangeScansCommand(CLI::App& app);
// Exit code: 0 when every scan was written, 1 on the first error (message on stderr).
int RunRangeScansCommand();

}  // namespace silhouette::eval
