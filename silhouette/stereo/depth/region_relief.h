// Whether a colour region stands in front of what surrounds it (ours). A wall or floor
// patch in a shade of a class's colours (a poster, a panel, a lit strip) can pass the
// class's colour, scale and shape; on object-free development pairs such patches were
// most of the answers given. An object's outline is, over much of its length, a depth
// step: the object's edge pixels are nearer than the surface beside them outside. A
// patch's outline is a colour edge on one surface: no step. Along the region's outline,
// the median trusted disparity just inside is compared with the median just outside,
// beyond the few pixels where the matcher's block carries an edge's disparity outward.
// Pure function: thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {

struct RegionReliefParams {
  // Inside: trusted pixels of the region within inside_px of its outline. Outside: trusted
  // pixels beyond gap_px and within gap_px + ring_px of it. All px at the map's size.
  // Ours: the 3 px texture window makes an edge's own texture 1-2 px deep. SGBM's path
  // costs carry an edge's disparity onto a weakly textured surface beside it, up to ~6 px
  // on a dark wall at 100 lux: with a gap of 2 a lamp's outline showed no step at all, with
  // 6 (and a ring of 10) two thirds of it did, while wall patches stayed below 5 %.
  int inside_px = 3;
  int gap_px = 6;
  int ring_px = 10;
  // Outline points sampled: every sample_step_px along the outline, at most max_points
  // spread evenly over it; each compares the pixels within window_px of it (at least the
  // ring's outer edge). Ours: 96 points fix a step fraction near the 0.1 threshold
  // within +-0.03 (one standard error), and bound the cost for large objects.
  int sample_step_px = 2;
  int max_points = 96;
  int window_px = 16;
  // A point is a step when inside is nearer than outside by more than step_px (map px).
  // Ours: SGBM's sub-pixel error on a noise texture is ~0.3 px; 1 px is 3 of them.
  double step_px = 1.0;
  // The region lies on its surroundings when at least min_points outline points could be
  // compared and fewer than min_step_fraction of them are steps.
  // Ours, from the development split's answers (object-free answers refused / correct
  // ones refused, of 17 / 936): 0.05: 9 / 9, 0.1: 10 / 11, 0.2: 10 / 33; most correct
  // ones refused were a wall patch of the right colour, right by luck.
  int min_points = 8;
  double min_step_fraction = 0.1;
  // It decides only where an object standing min_relative_gap of its distance before a
  // surface would make a step above step_px: d g / (1 + g) >= step_px at the inside's
  // median disparity d. Beyond, stereo cannot see the step and the region is undecided.
  // Ours: 0.2 is d >= 6 map px (5.3 m on a 12 cm, 525 px rig); without it, objects at
  // 0.2-0.5x of their base scale with the wall half their base distance behind them were
  // refused (development, beyond the thesis's ranges: 73 correct answers lost, 12 with it;
  // 8 and 6 object-free answers refused).
  double min_relative_gap = 0.2;
  Status Validate() const;
};

struct RegionRelief {
  int points = 0;             // outline points with trusted disparities inside and outside
  int steps = 0;              // of them, nearer inside by more than step_px
  double step_fraction = -1;  // steps / points; -1 when fewer than min_points
  // The median over the points of the inside's disparity (map px; 0 when no point).
  double median_disparity_px = 0;
  bool flat = false;  // lies on its surroundings (see min_step_fraction, min_relative_gap)
};

// `mask`: the region (CV_8UC1, nonzero inside) in full-size left-image pixels; `scene`:
// the pair's SceneDisparity, computed at least over ReliefBox(mask). InvalidArgument for
// bad params or maps that do not fit the mask.
Result<RegionRelief> MeasureRegionRelief(const cv::Mat& mask, const SceneDisparity& scene,
                                         const RegionReliefParams& params = {});

// The full-size box a SceneDisparity of the given shrink must cover for
// MeasureRegionRelief of `mask`.
cv::Rect ReliefBox(const cv::Mat& mask, int shrink, const RegionReliefParams& params);

}  // namespace silhouette
