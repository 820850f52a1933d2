// Why the fused rule missed a positive pair, read off its candidates (ours): where the
// stereo evaluation's failures lie, counted by the tool instead of by hand. A pair is
// lost at the first of these that holds for the true class's candidate:
//   colours not found    its colours found no region in the left image (or the pre-filter
//                        none in the shrunk image);
//   not in right view    the left region has no match in the right image (hidden there);
//   not measurable       found in both views, but no scale (too few rows, an unrectified
//                        look, too few edges near the median depth);
//   larger than trained  measured beyond the rule's errorP bound, larger than the class
//                        (a leak into a surface or thing of its colours that the
//                        background cut could not undo);
//   smaller than trained the same, smaller (a fragment: occluded, broken by shading);
//   score too low        within the bound, below the score threshold (colour or shape);
//   refused as flat      accepted, but its region lies flat on its surroundings;
//   another class first  accepted, and another class's candidate answered before it.
// Pure functions: thread-safe.
#pragma once

#include <vector>

#include "silhouette/stereo/recognise/stereo_recogniser.h"

namespace silhouette::eval {

enum class FusedLoss : int {
  kColoursNotFound = 0,
  kNotInRightView,
  kNotMeasurable,
  kLargerThanTrained,
  kSmallerThanTrained,
  kScoreTooLow,
  kRefusedFlat,
  kAnotherClassFirst,
};
inline constexpr int kFusedLosses = 8;
const char* FusedLossName(FusedLoss loss);  // "colours not found", ...

// REQUIRES: `candidates` from a kFused Recognise() with `models`, true_model an index into
// models; the pair's answer was not true_model. A true class missing from the candidates
// counts as colours not found.
FusedLoss ClassifyFusedLoss(const std::vector<StereoCandidate>& candidates,
                            const std::vector<StereoClassModel>& models, int true_model,
                            const StereoRecogniser::Params& params);

}  // namespace silhouette::eval
