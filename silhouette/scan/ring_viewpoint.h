// Where a spinning lidar sat in a point list that is not in its own frame: the centre
// from which each beam's points keep one elevation. Each beam of a spinning lidar sweeps
// a cone about the spin axis, so seen from the true centre a ring's points share an
// elevation; from anywhere else (Argoverse 2's sweeps are in the vehicle frame, the
// upper unit 1.35 m ahead of the origin and 1.64 m up) the near points' elevations and
// azimuths drift with parallax, rings interleave by azimuth and a pedestrian in front of
// a facade is read as stripes of both. Ours: the point format carries no sensor origin.
// Pure function: thread-safe.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "silhouette/core/result.h"

namespace silhouette {

struct RingViewpointParams {
  // Points used for the fit, taken evenly over the list: the centre is three numbers,
  // and a 100k-point sweep's every point would cost more than organizing it.
  int max_samples = 8000;
  // Only points within this horizontal distance of the list's origin: parallax is
  // largest near the sensor (an offset d moves a point at range r by about d / r rad),
  // so far points add time and little information.
  double max_distance_m = 40.0;
  // Robust fit (Huber) on elevation residuals: beyond this a residual (a point of
  // another surface returned by a neighbouring beam, a second return) weighs less.
  double huber_deg = 0.2;
  // Gauss-Newton steps; the fit has converged when a step moves the centre less
  // than step_tolerance_m.
  int max_iterations = 20;
  double step_tolerance_m = 1e-4;
  // The list's origin is kept unless the fitted centre cuts the rings' robust
  // elevation spread to at most this share of what it is from the origin and lies
  // more than min_offset_m from it: a list in the sensor's own frame (the Scan
  // contract; every simulated lidar) is organized exactly as before.
  double max_spread_ratio = 0.5;
  double min_offset_m = 0.05;
  // And never farther than this from the origin (a vehicle is a few metres long).
  double max_offset_m = 10.0;
  Status Validate() const;
};

struct RingViewpoint {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // in the list's frame
  bool moved = false;               // centre differs from the origin (the fit was kept)
  double spread_at_origin_deg = 0;  // robust RMS of elevation residuals from the origin
  double spread_at_centre_deg = 0;  // ... from the fitted centre
};

// The centre of the rings of `points` (rings[i] the beam id of points[i]; ids outside
// [0, 65535] and non-finite or (0,0,0) points are left out), or the origin when the fit
// is not kept.
// InvalidArgument when the sizes differ or params are bad; the origin (moved = false)
// when fewer than two rings have three usable points.
Result<RingViewpoint> EstimateRingViewpoint(const std::vector<Eigen::Vector3f>& points,
                                            const std::vector<int>& rings,
                                            const RingViewpointParams& params = {});

}  // namespace silhouette
