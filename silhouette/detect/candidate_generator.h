// Object candidates of one view beyond the single contours of Stiene 2006 Fig. 2: an
// object the cascade split into several contours (an arm or a carried bag in front of
// the body, a leg cut off by a depth step) is still one candidate, the union of the
// parts. Two contours are parts of one object when their regions come within
// `neighbour_px` of each other in the range image and their 3D points within
// `max_gap_m` there (the metric gap criterion of segmentation-by-distance, as in
// Bogoslavskyi & Stachniss 2016's range-image clustering, ours in metres). Every
// connected set of up to `max_parts` such parts is a candidate, with an outline drawn
// around the parts and the gaps between them. Immutable: thread-safe.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "silhouette/contours/contour.h"
#include "silhouette/core/result.h"
#include "silhouette/detect/segmenter.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// Stage name in StageTimes (beside the segmenter's).
inline constexpr const char* kStageCandidates = "candidates";

struct Candidate {
  Contour contour;         // its outline in the view's range image
  std::vector<int> parts;  // indices into the view's contours, ascending; one = a single
};

struct ViewCandidates {
  // The single contours first (candidate i is contour i), then the unions.
  std::vector<Candidate> candidates;
  // Per pixel, the contour whose filled region covers it (-1: none); where regions
  // nest, the inner (smaller) one.
  cv::Mat1i region_of_pixel;
};

class CandidateGenerator {
 public:
  struct Params {
    // Off: the paper's candidates, every contour on its own.
    bool unions = true;
    // Regions this close in the image are neighbours: the binariser's gap between an
    // arm and the body behind it is 1-3 px at 4 px/deg. Scaled with the image's
    // resolution (a depth camera's image is finer), as the segmenter scales its stages.
    int neighbour_px = 3;
    double reference_pixels_per_degree = 4.0;
    // Neighbours whose nearest points lie within this 3D distance are one object. An arm
    // held 0.2-0.3 m in front of the body must join it; a person a step (0.5 m) in
    // front of a wall must not.
    double max_gap_m = 0.3;
    // Parts per union: a person splits into at most arms, body, legs.
    int max_parts = 4;
    // Unions per view, smallest first: bounds the descriptor cost (~0.25 ms each).
    int max_unions = 48;
    // A union larger than this along any axis (m) is a room's furniture, not one object
    // of the classes a robot registers (a person with arms spread: ~2 m).
    double max_union_size_m = 2.5;
    Status Validate() const;
  };

  explicit CandidateGenerator(const Params& params) : params_(params) {}

  // InvalidArgument for bad params or when the view's image does not match the scan.
  Result<ViewCandidates> Generate(const Scan& scan, const ViewSegmentation& view) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

// Centroid, extent and count of the valid scan points of a candidate's parts (the
// pixels whose region is one of them: not the background seen through its gaps).
struct PointsSummary {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent_m = Eigen::Vector3d::Zero();
  int num_points = 0;
};
PointsSummary SummarisePartPoints(const Scan& scan, const RangeImage& image,
                                  const cv::Mat1i& region_of_pixel, const Candidate& candidate);

}  // namespace silhouette
