// `silhouette-sim stereo`: one rendered stereo pair of an evaluation object under one
// condition step (tools/sim/stereo_scenes.h), written to a folder as left.png,
// right.png, mask.png (the object's left-image pixels, 0/255), disparity.png (the left
// ground-truth disparity x 256 as 16-bit, 0 = none: the KITTI convention),
// calibration.yml (OpenCV FileStorage: P1, P2, image_width, image_height, as
// stereoRectify writes them) and truth.yml (object, condition, true 3D scale, distance,
// measured occlusion).
#pragma once

#include <CLI/CLI.hpp>

namespace silhouette::sim {

// Registers the subcommand on `app`; RunStereoCommand() runs it when it was parsed.
CLI::App* AddStereoCommand(CLI::App& app);
// Exit code: 0 on success, 1 on error (message on stderr).
int RunStereoCommand();

}  // namespace silhouette::sim
