// Turns one training scan with its objects marked into labelled contours (Stiene 2006
// sec. 5): the scan is segmented under each training view into candidates (contours and
// unions of contours that are parts of one object, CandidateGenerator); a candidate is
// positive when it holds most of one marked instance and most of its pixels come from
// that instance's points, a negative ("the other contours") when few of its pixels are
// marked at all; candidates in between are ambiguous and dropped. Several instances may
// be marked in one scan (three chairs): each is a positive of its own, and none of them
// becomes a negative. Immutable: thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/core/result.h"
#include "silhouette/detect/candidate_generator.h"
#include "silhouette/detect/segmenter.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

struct LabelledContour {
  int view_index = 0;
  Contour contour;
  bool positive = false;
  double marked_fraction = 0;  // of the contour's pixels that map to marked points
  int instance = 0;            // the marked instance a positive shows; 0 for negatives
  int parts = 1;               // contours the candidate unites
};

// How well the best candidate of any view showed one marked instance: why an instance
// has no positive (split: low coverage; joined to its surroundings: low purity).
struct InstanceCoverage {
  int instance = 0;     // the marking value
  int positives = 0;    // candidates labelled positive for it, over all views
  double coverage = 0;  // of its rendered pixels, in the candidate holding most of it
  double purity = 0;    // that candidate's pixels that show it
};

class ExampleLabeller {
 public:
  // Augmentation (ours): virtual cameras around each marked instance, whose positives of
  // that instance join the example's (view_index beyond the training views'; negatives
  // stay those of the training views). The scan's own points seen from where a user's
  // next scan might stand: a person a little turned, nearer or farther, from a higher
  // or lower sensor, so that few marked scans teach more than their own outlines.
  // Computed from the scan when the example is labelled, like the training views. Off
  // by default (every list empty): on the wild dev split, 10 training scans, yaws of
  // +-20 or +-30 deg, distances x0.7 and x1.4 or heights +-0.3 m moved c7's test AUC
  // between -0.002 and +0.017 with no setting better in every run, and with 40 scans
  // +-30 deg lowered it (0.9718 -> 0.9675; docs/EVALUATION_RANGE.md).
  struct ObjectViews {
    // Cameras orbiting the instance's vertical axis through its centroid by these
    // angles (deg), looking at it as the scanner did; within what a 2.5D scan still
    // shows (beyond about 30 deg its far side is missing).
    std::vector<double> yaw_deg = {};
    // Cameras moved along the line to the centroid: its distance times these.
    std::vector<double> distance_factors = {};
    // Cameras raised (or lowered, < 0) along up by these (m).
    std::vector<double> heights_m = {};
  };

  struct Params {
    Segmenter::Params segment;
    // The detector's candidates, so training sees what recognition classifies.
    CandidateGenerator::Params candidates;
    std::vector<Eigen::Isometry3d> views = DefaultTrainingViews();
    ObjectViews object_views;
    // "Most of the pixels": positive at or above this marked fraction.
    double positive_min_fraction = 0.5;
    // ... and only when it holds at least this fraction of the object's rendered pixels
    // ("correct segmentation", sec. 5): fragments of a split object are dropped, not
    // learnt as the object. Ours; 0 = the fraction test alone.
    double positive_min_coverage = 0.7;
    // Negative at or below this fraction; in between is ambiguous.
    double negative_max_fraction = 0.1;
    // Unions of unmarked contours are negatives too: recognition classifies them.
    bool union_negatives = true;
    Status Validate() const;
  };

  explicit ExampleLabeller(const Params& params);

  // `marked` has one value per scan cell: 0 background, k > 0 the object instance k
  // (a single object: 1). `coverage`, when given, receives one entry per marked
  // instance, by rising value. InvalidArgument when sizes disagree or no point is marked.
  Result<std::vector<LabelledContour>> Label(
      const Scan& scan, const std::vector<uint8_t>& marked,
      std::vector<InstanceCoverage>* coverage = nullptr) const;

 private:
  // Labels the candidates of one view into `out`; with only_instance > 0 keeps that
  // instance's positives alone. `instances` (may be null) gathers coverage and counts.
  Status LabelView(const Scan& scan, const LabelGrid& labels, const std::vector<uint8_t>& marked,
                   const Eigen::Isometry3d& view, int view_index, int only_instance,
                   std::map<int, InstanceCoverage>* instances,
                   std::vector<LabelledContour>* out) const;

  Params params_;
  Segmenter segmenter_;
  CandidateGenerator candidates_;
};

// The view_from_scanner transforms of `views` around an object centred at `centre`
// (scanner frame), `up` its vertical axis: yaws first, then distances, then heights.
// Empty for a centre at the scanner or not finite.
std::vector<Eigen::Isometry3d> ObjectViewsAround(const Eigen::Vector3d& centre,
                                                 const Eigen::Vector3d& up,
                                                 const ExampleLabeller::ObjectViews& views);

// Marks for the ways a client can mark the object:
// points inside an axis-aligned box (scanner frame);
std::vector<uint8_t> MarkPointsInBox(const Scan& scan, const Eigen::Vector3d& min_m,
                                     const Eigen::Vector3d& max_m);
// listed point indices (InvalidArgument naming the first out-of-range index);
Result<std::vector<uint8_t>> MarkPointIndices(const Scan& scan,
                                              const std::vector<int64_t>& indices);
// pixels of a mask over the scanner's own range image (view identity), which must have
// that image's size (InvalidArgument giving the expected size otherwise).
Result<std::vector<uint8_t>> MarkPointsUnderMask(const Scan& scan, const cv::Mat1b& mask,
                                                 const Segmenter& segmenter);

}  // namespace silhouette
