// The room surfaces of a rectified pair as planes of disparity (ours). A flat textured
// wall or floor maps to d = a x + b y + c in the image, whatever its pose; a flat-painted
// object standing before it is nearer (larger d) on the few pixels where it has texture
// (its edges, its paint borders). BackgroundCut fits such planes inside a region and
// asks which of its pixels are nearer than them. These are planes
// in the image, not SupportPlaneFinder's 3D floor of a scan. Pure functions: thread-safe.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {

struct DisparityPlaneParams {
  // A plane is a surface when it explains at least this share of the pixels it is fitted
  // on. Ours: 0.2 leaves an object's own painted edges (a few percent) alone.
  double min_plane_fraction = 0.2;
  // Or, where at least min_textured_share of the pixels have trusted disparities, when it
  // explains at least min_textured_plane_fraction of those: a dark wall at low light is
  // textured in few of its pixels, and a plane through all of them explained 15 % of a
  // region that joined it, never 20 %. An untextured object's trusted pixels are its
  // edges, a few percent of it. Ours: 0.1 and 0.5 (development: 3 pairs fixed, none
  // lost; beyond the thesis's ranges 2 fixed, none lost). min_textured_share 0: off.
  double min_textured_share = 0.1;
  double min_textured_plane_fraction = 0.5;
  // Distance (px at the disparity map's size) within which a disparity lies on a plane,
  // and by which it must be nearer to count as in front of it. Ours: SGBM's sub-pixel
  // error on a noise texture is ~0.3 px; 1 px is 3 of them.
  double plane_tolerance_px = 1.0;
  // Planes fitted at most: a wall and the floor.
  int max_planes = 2;
  // RANSAC samples per plane, and their seed (fixed: one answer per input).
  int ransac_iterations = 200;
  uint32_t seed = 1;
  // Samples a plane is scored on at most, spread evenly over all: a wall region holds
  // ~50k; 2000 fix a plane's share within ~1 %, at 1/25 of the cost.
  int max_ransac_samples = 2000;
  Status Validate() const;
};

struct DisparityPlane {
  double a = 0, b = 0, c = 0;  // d = a x + b y + c, at the disparity map's size
  double At(int x, int y) const { return a * x + b * y + c; }
};

// The surfaces among the pixels of `where` (CV_8UC1 at the scene's size) whose
// disparity is trusted (SceneDisparity::Trusted): up to max_planes planes, each explaining at least
// min_plane_fraction of where's pixels (textured or not), or of its trusted pixels as
// min_textured_share and min_textured_plane_fraction say; none when no plane does.
std::vector<DisparityPlane> FitDisparityPlanes(const SceneDisparity& scene, const cv::Mat& where,
                                               const DisparityPlaneParams& params);

// Whether the pixel (x, y) of the scene has a disparity nearer than every plane by more
// than the tolerance, and its block matches the right view better at that disparity than
// at any plane's: else the matcher may have given a surface's pixel beside an edge the
// edge's disparity.
bool NearerThanPlanes(const SceneDisparity& scene, const std::vector<DisparityPlane>& planes, int x,
                      int y, const DisparityPlaneParams& params);

}  // namespace silhouette
