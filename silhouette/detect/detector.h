// Chains the stages of the range pipeline: segmentation per view, candidates (each
// contour, and unions of contours that are parts of one object), descriptors per
// candidate, each class's SVMs, non-maximum suppression of candidates that share a part,
// and the 3D position of each detection.
// Immutable: Run() is thread-safe (models are shared read-only).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/core/result.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "silhouette/detect/candidate_generator.h"
#include "silhouette/detect/detection.h"
#include "silhouette/detect/segmenter.h"

namespace silhouette {

class Detector {
 public:
  // The server's configuration: fixed for the detector's life.
  struct Params {
    Segmenter::Params segment;
    CandidateGenerator::Params candidates;
    ContourDescriptors::Params descriptors;
    Status Validate() const;
  };

  // What one recognition asks for (the server fills it from each request's options).
  struct Options {
    // Views to render (paper: testing uses one, the scanner's own).
    std::vector<Eigen::Isometry3d> views = {Eigen::Isometry3d::Identity()};
    // Reported when score - threshold >= min_margin.
    double min_margin = 0.0;
    // Descriptors to use; empty = every descriptor the class has a model for.
    std::vector<DescriptorKind> descriptors_to_use;
    Status Validate() const;
  };

  // Polled between stages; returning a non-OK Status (CANCELLED, DEADLINE_EXCEEDED)
  // stops the run with that status.
  using CancelCheck = std::function<Status()>;

  // Builds the stages once: the Zernike and ART basis tables alone take ~25 ms, several
  // times the rest of a scan's work, so a detector is made once and shared, not per
  // scan. Invalid params are reported by every Run().
  explicit Detector(const Params& params);

  // InvalidArgument for a bad scan, params or options; FailedPrecondition when no point
  // is left after floor removal. An empty `models` list gives contours but no
  // detections.
  Result<Recognition> Run(const Scan& scan,
                          const std::vector<std::shared_ptr<const ClassModel>>& models,
                          const Options& options, const CancelCheck& cancel = {}) const;

  const Segmenter& segmenter() const { return segmenter_; }
  const CandidateGenerator& candidates() const { return candidates_; }
  const ContourDescriptors& descriptors() const { return descriptors_; }

 private:
  Status valid_;  // params.Validate(), reported by Run
  Segmenter segmenter_;
  CandidateGenerator candidates_;
  ContourDescriptors descriptors_;
};

}  // namespace silhouette
