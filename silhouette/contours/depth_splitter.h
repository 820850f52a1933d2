// Splits the binarised regions of a range image where the surface breaks in depth, after
// Bogoslavskyi & Stachniss 2016 ("Fast range image-based segmentation of sparse 3D laser
// scans"): two 4-neighbouring pixels are one object when the angle beta between
// the longer of their two beams and the line joining their two points exceeds a
// threshold. A surface seen face-on gives beta near 90 deg, a depth step (a person in
// front of the wall it touches, a box against a cupboard) a beta near 0, whatever the
// range. The adaptive threshold (binariser.h) keeps such touching surfaces in one region
// when the step is below the renderer's max_jump_m; this stage labels each region's
// pixels by that 3D connectivity (breadth-first over the 8-neighbourhood: the paper's 4
// plus the diagonals, so that a region the contour follower sees as one, a thin leg
// through dropouts, stays one where nothing cuts it; a diagonal is judged at the smaller
// axis step, so that a cut does not leak round its corner), so that
// ContourExtractor::ExtractParts emits each part as a contour of its own. Parts of one
// object cut apart (an arm in front of the body) are rejoined by the candidate
// generator's unions. Immutable: thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/range_image/range_image.h"

namespace silhouette {

// Part label of each pixel of a binary image: 0 off (or without a valid range), 1..count
// the parts, each 8-connected.
struct RegionParts {
  cv::Mat1i label;
  int count = 0;
};

class DepthSplitter {
 public:
  struct Params {
    // Off: every binarised region is one contour, as in Stiene 2006 Fig. 2. Default off,
    // measured on the dev split (docs/EVALUATION_RANGE.md, "Splitting merged contours"):
    // on the wild protocol 21 of 40 persons come out as one candidate against 20
    // without, with c7 finding 14/40 (15/40) at 4 (5) false positives and AUC 0.9230
    // (0.9270); on the paper protocol 5 false positives (4) and AUC 0.9911 (0.9922).
    bool enabled = false;
    // With `enabled` false the split still runs on a range image drawn at this many
    // pixels per degree or more: the resolution follows the sensor
    // (RangeImageRenderer::Params::resolution_from_sensor), so a depth camera's frame is
    // drawn at about 10 px/deg while 3DLS and lidar scans stay at 4. Ours, measured on the
    // dev split's depth camera frames (docs/EVALUATION_RANGE.md, "A depth camera"): on
    // the paper protocol, persons found 18/30 -> 29/30 at 0 false positives, c7 AUC
    // 0.938 -> 0.995, persons that come out as one candidate 24/30 -> 30/30; the
    // renderer's fixed 0.3 m jump keeps a person and the chair just behind it in one
    // region, where the beams' angle tells them apart. 0: `enabled` alone decides.
    double enable_from_pixels_per_degree = 6.0;
    // Whether the split runs on an image drawn at `pixels_per_degree`.
    bool EnabledAt(double pixels_per_degree) const {
      return enabled || (enable_from_pixels_per_degree > 0 &&
                         pixels_per_degree >= enable_from_pixels_per_degree);
    }
    // Least beta of one object: the 10 deg Bogoslavskyi & Stachniss 2016 use.
    // At 3 m and 0.25 deg per pixel it cuts depth steps above ~7 cm between neighbouring
    // pixels (15 cm between the 0.5 deg cells of a 3DLS scan), and keeps any surface
    // tilted less than 80 deg from facing the sensor. Must lie in (0, 90) deg.
    Angle min_angle = Degrees(10);
    // Neighbours whose ranges differ by less than this are one object whatever beta:
    // where pixels lie much closer together than the sensor's noise or depth
    // quantisation (a depth camera at 17 px/deg: 1 mm apart at 1 m, quantised in ~3 mm
    // steps), beta measures the noise, not the surface. Ours: 3 cm, below the 5 cm per
    // pixel a 0.1 m step between 0.5 deg cells leaves at 4 px/deg. 0: the paper's rule.
    double min_step_m = 0.03;
    Status Validate() const;
  };

  explicit DepthSplitter(const Params& params) : params_(params) {}

  // Labels the on pixels of `binary` (the binariser's output for `image`) by 3D
  // connectivity. Pixels whose range is not positive and finite are label 0. Without
  // `enabled`, each 8-connected region of `binary` is one part (the segmenter then
  // skips this stage and follows the regions' contours directly). InvalidArgument for bad
  // params, an empty or mis-sized binary, or an image without a projection.
  Result<RegionParts> Split(const RangeImage& image, const cv::Mat1b& binary) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace silhouette
