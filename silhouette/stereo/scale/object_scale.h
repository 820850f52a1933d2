// The 3D scale of an object from its triangulated stereo matches (Byeon 2010 sec. 3.3):
// D = the largest Euclidean distance between two of the points (eq. 3.5, "the maximum
// pairwise feature"). The thesis takes the maximum because occluding one part of the
// object changes the distances there while the extreme pair usually survives. Since it
// is a maximum, one badly triangulated point can set it: `max_depth_from_median_m`
// optionally drops points far in depth from the object's median first (off by default,
// as in the thesis). Classes are compared with ErrorP (eq. 3.6).
// Immutable after construction: Measure() may run on many threads at once.
#pragma once

#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

// What Measure() found.
struct ObjectScaleMeasurement {
  double scale_m = 0;           // D, metres
  int first = -1, second = -1;  // the indices into the matches of the pair that spans D
  int points_used = 0;          // matches kept (all, unless depth outliers were dropped)
  double median_depth_m = 0;    // median z of all matches
};

class ObjectScale {
 public:
  struct Params {
    // Fewest matches (after outlier removal) for a scale: one pair, the thesis's
    // minimum ("all objects could have at least one pairwise feature", sec. 3.3).
    int min_matches = 2;
    // Drops matches whose depth differs from the median depth of all matches by more
    // than this, metres; 0 keeps every match (the thesis). Set it to about the deepest
    // object's depth extent: a wrong match at 1.5 m with a 12 cm baseline is off by
    // ~3.5 cm of depth per pixel of disparity error, so it removes gross mismatches only.
    double max_depth_from_median_m = 0;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit ObjectScale(const Params& params) : params_(params) {}

  // D of `matches` (their `point`s). InvalidArgument for invalid Params or a
  // non-finite point ("matches[2].point: not finite"); FailedPrecondition when fewer
  // than min_matches matches remain (saying whether outlier removal dropped some).
  Result<ObjectScaleMeasurement> Measure(const std::vector<StereoMatch>& matches) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

// The two of `points` farthest apart (eq. 3.5's maximum; first < second), and their
// distance. first = second = -1 and distance 0 for fewer than two points.
struct FarthestPairResult {
  int first = -1, second = -1;
  double distance = 0;
};
FarthestPairResult FarthestPair(const std::vector<Eigen::Vector3d>& points);

// errorP = |train_d - test_d| / (train_d + test_d) * 100 (eq. 3.6): 0 for equal scales,
// 100 when one is 0; symmetric. InvalidArgument when either is negative or not finite,
// or both are 0.
Result<double> ErrorP(double train_d, double test_d);

}  // namespace silhouette
