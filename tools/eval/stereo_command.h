// `silhouette-eval stereo`: the stereo pipeline's evaluation (Byeon 2010): the
// thesis's Table 4.1 on rendered pairs of the catalogue's meshes, for the thesis's rule,
// the fused rule and shape context (tools/eval/stereo_evaluation.h), and the 3D scale
// on the Middlebury pairs against their ground truth (tools/eval/stereo_middlebury.h).
#pragma once

#include <CLI/CLI.hpp>

namespace silhouette::eval {

// Registers the subcommand on `app`; RunStereoCommand() runs it when it was parsed.
CLI::App* AddStereoCommand(CLI::App& app);
// Exit code: 0 on success, 1 on error (message on stderr).
int RunStereoCommand();

}  // namespace silhouette::eval
