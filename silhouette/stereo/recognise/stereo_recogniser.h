// Recognition of a non-textured object in a rectified stereo pair against stored
// classes (Byeon 2010 sec. 3.3-4). For every class, its colour descriptor segments the
// object in both views and the pair is measured (StereoMeasurer): the object's 3D scale
// testD, compared with the class's trainD by errorP (eq. 3.6). Two decision rules:
// - kThesis: the class of the smallest errorP wins, if it is at most max_error_p. Where
//   two classes have similar sizes (the thesis's TV and bookcase) it cannot tell them
//   apart: its own weakness (sec. 4.2).
// - kFused (ours): compares 3D scales by the silhouette scale (SilhouetteScale,
//   far steadier than D; D where a class has no silhouette scale stored), also compares the
//   segmented silhouette with the class's training silhouettes by the range pipeline's contour
//   descriptors (rotation-invariant ones: Zernike and ART magnitudes, so the thesis's roll
//   condition does not change them), and ranks by a weighted sum of the scale agreement exp(-errorP
//   / scale), the colour similarity and the shape similarity.
// Immutable after construction: Recognise() is thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "silhouette/stereo/depth/background_cut.h"
#include "silhouette/stereo/depth/region_relief.h"
#include "silhouette/stereo/depth/scene_disparity.h"
#include "silhouette/stereo/recognise/fused_rule_fit.h"
#include "silhouette/stereo/recognise/stereo_measurer.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

// One class as the recogniser uses it, prepared once from its stored signature.
struct StereoClassModel {
  int64_t class_id = 0;
  std::string class_name;
  ColourDescriptor colour;   // the first example's: what segments the object
  double train_scale_m = 0;  // trainD: the median of the examples' D (0: none has one)
  // The median of the examples' silhouette scales (0: none has one, older examples).
  double train_silhouette_scale_m = 0;
  // The median of their region_silhouette_scale_m (0: none has one).
  double train_region_silhouette_scale_m = 0;
  std::vector<ContourFeatures> shapes;  // per example with usable features, its outline's
};

enum class StereoRule : int { kThesis = 1, kFused = 2 };
const char* StereoRuleName(StereoRule rule);  // "thesis", "fused"

struct StereoCandidate {
  int model = -1;                 // index into the models passed to Recognise()
  bool measured = false;          // colours found and a 3D scale measured
  std::string why_not;            // when not measured: the stage's message
  double scale_m = 0;             // testD under this class's colours (0: no D measured)
  double error_p = 100;           // eq. 3.6 on D; 100 when not measured
  double silhouette_scale_m = 0;  // the silhouette scale under this class's colours
  // Eq. 3.6 on the silhouette scales; 100 when either is 0. Under kFused with
  // compare_region_scale, the smaller of those against the class's two scales.
  double silhouette_error_p = 100;
  // The errorP the rule compared: error_p (kThesis); silhouette_error_p, or error_p for
  // a class without a silhouette scale (kFused).
  double rule_error_p = 100;
  double colour_similarity = 0;
  double shape_similarity = 0;  // fused rule only
  double score = 0;             // the rule's ranking value, higher = better
  bool accepted = false;        // passes the rule's threshold
  bool background_cut = false;  // measured on masks cut free of their background (kFused)
  // kFused, the answer's: the share of its region's outline that is a depth step
  // (RegionRelief; -1: not measured), and whether it was refused for lying flat on what
  // surrounds it.
  double relief_step_fraction = -1;
  double relief_disparity_px = 0;  // RegionRelief::median_disparity_px
  bool flat = false;
};

struct StereoRecognition {
  std::vector<StereoCandidate> candidates;  // best first; measured before unmeasured
  // Index into candidates; -1: none accepted. The first candidate, or under kFused the
  // first one not refused for lying flat on its surroundings (those before it are).
  int answer = -1;
  // The measurement of the answer, else of the candidate that would have been it.
  std::optional<StereoMeasurement> measurement;
  StageTimes times;
};

class StereoRecogniser {
 public:
  struct Params {
    StereoMeasurer::Params measurer;
    StereoRule rule = StereoRule::kFused;
    // kThesis: the largest errorP (percent) still accepted. The thesis gives none; ours:
    // 10 % is trainD and testD differing by a factor 1.22, beyond the 3 % measurement
    // target and the scale jitter of matched corners.
    double max_error_p = 10;
    // kFused: scale agreement exp(-errorP / error_p_scale), and the weights of scale,
    // colour and shape agreement (each in [0, 1]) and the lowest score accepted. Ours:
    // fitted by the command in fused_rule_fit.h (a grid search on recognitions of the
    // development split's validation rooms; docs/results/stereo_fit.md), never by hand.
    double error_p_scale = fitted::kFusedRule.error_p_scale;
    double weight_scale = fitted::kFusedRule.weight_scale;
    double weight_colour = fitted::kFusedRule.weight_colour;
    double weight_shape = fitted::kFusedRule.weight_shape;
    double min_score = fitted::kFusedRule.min_score;
    // kFused: the largest errorP accepted whatever the score, so that a class of the
    // right colour and shape but the wrong size is not taken (colour and shape alone
    // reach ~0.6). Fitted with the weights.
    double max_error_p_fused = fitted::kFusedRule.max_error_p;
    // Pre-filter (ours, for the 20 ms budget): the left image shrunk by this factor
    // (one pixel sampled per block, no median: a block mean blended a thin part with what
    // is behind it, and heldout_dev's desk at 8 m was lost) is segmented first with every
    // class's colours, and the full measurement runs only for the classes found there;
    // most classes' colours are absent from a scene, and a shrunk image costs
    // 1/factor^2. 1: off. Its smallest object is a quarter of the measurement's. It only
    // says whether the colours are there: the measurement
    // then searches the whole image, since the coarse match can be another thing of the
    // object's colours (restricted to its box: 78.8 % of a quick development run, 80.6 %
    // with the whole image).
    int prefilter_shrink = 4;
    // kFused (ours): a class not accepted on the best region of its colours is measured
    // on up to this many next regions (ColourSegmenter::SegmentRegions; only those whose
    // colours could still reach the score they need), each as a marked object is; the
    // first one accepted with at least other_region_min_score stands. A wall panel or another thing
    // in a shade of the class's colours can be larger than the object (a blue panel
    // beside a blue chair), and the thesis takes the largest. Ours: 2, development split
    // 85.1 % -> 86.6 %, beyond the thesis's ranges 61.0 % -> 63.2 %. 0: off.
    int other_regions = 2;
    // A smaller region must be more convincing than the best one: another class's wall
    // patch or distractor is then also measured, and at min_score alone answered more
    // object-free pairs. So must a background cut of a region whose own colours could not
    // reach min_score (see cut_background). Ours, on the development split (correct / object-free
    // answered none / extended run): 0 (min_score alone): 86.5 / 89.1 / 63.2 %; 0.85: 86.6 / 90.0 /
    // 63.3 %; 0.9: 86.6 / 90.0 / 63.2 % with the fewest false positives of these; 0.95:
    // 86.5 / 90.9 / 62.6 %.
    double other_region_min_score = 0.9;
    // kFused (ours): the silhouette scale is also compared with the class's region scale
    // (StereoExample::region_silhouette_scale_m), and the closer of the two counts. The
    // largest region of a class's colours is what recognition measures; a class with
    // parts apart from it (the robot's arms) was registered larger than it is ever found
    // (development split 87.3 % -> 88.2 %, robot 62 -> 72 %; beyond the thesis's ranges
    // 63.6 % -> 65.7 %, no pair lost).
    bool compare_region_scale = true;
    // kFused (ours): a class not accepted whose silhouette scale comes out larger than
    // trained is measured once more on its masks cut free of the textured wall, floor or
    // occluder they joined (SceneDisparity where the region lies, BackgroundCut), and the
    // better scoring of the two measurements stands; where the region's colours could not
    // reach min_score (the wall's pixels pulled them off), the cut must score
    // other_region_min_score (development 86.6 % -> 87.3 %, no pair lost; cutting every
    // such region, not only those beyond max_error_p_fused: 88.2 % -> 89.1 %).
    // A room surface in a shade of the object's colours that touches it makes such a
    // leak (docs/EVALUATION_STEREO.md, "Where it is lost").
    bool cut_background = true;
    SceneDisparityParams disparity;
    BackgroundCutParams background_cut;
    // kFused (ours): the answer is refused when its region lies on the wall or floor around
    // it instead of standing before them (RegionRelief): a patch of a room surface in a
    // class's shade is no object (docs/EVALUATION_STEREO.md, "Where it is lost").
    bool check_relief = true;
    RegionReliefParams relief;
    // The contour descriptors compared by kFused (rotation-invariant ones).
    std::vector<DescriptorKind> shape_descriptors = {DescriptorKind::kZernike,
                                                     DescriptorKind::kArt};
    ContourDescriptors::Params descriptors;
    Status Validate() const;
  };

  explicit StereoRecogniser(const Params& params);

  // The class model of a stored signature. InvalidArgument when it has no example, or
  // an example with a negative or non-finite scale, or with neither scale.
  Result<StereoClassModel> Prepare(const StereoSignature& signature) const;

  // Errors: InvalidArgument for a bad pair, bad Params or no models; FailedPrecondition
  // when every model whose colours were found failed at matching because the pair looks
  // unrectified and the whole scene (phase correlation of the two views) is shifted
  // vertically too. Otherwise OK, with every model as a candidate (unmeasured ones say
  // why): when no model's colours are in the images, that is the answer "none of them",
  // as a robot asks for it, not an error.
  Result<StereoRecognition> Recognise(const StereoPair& pair,
                                      const std::vector<StereoClassModel>& models) const;

  const Params& params() const { return params_; }

  // The kFused rule's score of a candidate from its three agreements (errorP of the
  // scales, colour and shape similarity), and whether it is accepted: what Recognise()
  // ranks by, for tools that refit the weights offline.
  static double FusedScore(const Params& params, double error_p, double colour_similarity,
                           double shape_similarity);
  static bool FusedAccepted(const Params& params, double score, double error_p);

 private:
  // The candidate's figures from `m`, the measurement of `model` (c->model set): its
  // errorPs, similarities, score and acceptance under the rule; c->measured false with
  // c->why_not when the rule has nothing to compare (the thesis rule without a D).
  Status Score(const StereoClassModel& model, const StereoMeasurement& m, StereoCandidate* c,
               StageTimes* times) const;
  // Whether `c`'s region may have joined its background (see cut_background; asked under
  // kFused with it on), and the score a cut could give it with the region's colours and a
  // perfect scale and shape (the cut region's own colours can score higher: see the .cc).
  bool LeakSuspected(const StereoClassModel& model, const StereoCandidate& c) const;
  double CutScoreBound(double colour_similarity) const;
  // `left_mask`, a left region found otherwise than as the best of `model`'s colours (a
  // cut by depth, a next region), measured as a marked object is, with its own pixels'
  // colours, and scored into `scored` (scored->model set); nullopt when it is not seen in
  // the right view or has no scale. Errors: describing or scoring it failed.
  Result<std::optional<StereoMeasurement>> MeasureFoundRegion(
      const StereoPair& pair, const StereoPairPrep& prep, const StereoClassModel& model,
      const cv::Mat& left_mask, StereoCandidate* scored, StageTimes* times) const;
  // `model` measured in `pair` and scored into `c` (c->model set): on the best region of
  // its colours in the left image, or under kFused, when that is not accepted, on the
  // first of the other_regions after it that is (see other_regions). Errors: the best
  // region's refusal when no region stands (InvalidArgument for bad input). OK:
  // c->measured may still be false (the thesis rule without a D).
  Result<StereoMeasurement> MeasureClass(const StereoPair& pair, const StereoPairPrep& prep,
                                         const StereoClassModel& model,
                                         const std::function<bool()>& scene_rectified,
                                         StereoCandidate* c, StageTimes* times) const;
  // The scene disparities of one pair computed so far (a background cut's serves the
  // relief of its region after it): each over its region (full-size left pixels).
  using DisparityCache = std::vector<std::pair<cv::Rect, SceneDisparity>>;
  // A SceneDisparity of `pair` covering `region`: one in `cache` that does, else computed
  // over `region` and kept there.
  Result<const SceneDisparity*> DisparityOver(const StereoPair& pair, const StereoPairPrep& prep,
                                              const cv::Rect& region, DisparityCache* cache) const;
  // `c` and its measurement `m` of `model` replaced by those on masks cut free of their
  // background, when that scores better; unchanged when no background is found or
  // nothing measurable is left.
  Status CutBackgroundAndRescore(const StereoPair& pair, const StereoPairPrep& prep,
                                 const StereoClassModel& model, StereoCandidate* c,
                                 StereoMeasurement* m, DisparityCache* disparities,
                                 StageTimes* times) const;
  // `c`, the answer, refused (accepted false, flat true) when its region `m` lies on the
  // surfaces around it; its relief recorded either way.
  Status CheckRelief(const StereoPair& pair, const StereoPairPrep& prep, const StereoMeasurement& m,
                     StereoCandidate* c, DisparityCache* disparities, StageTimes* times) const;
  // The shape features of an outline; kinds that are degenerate for it are left out.
  ContourFeatures ShapeFeatures(const std::vector<cv::Point>& outline) const;
  // Mean over shape_descriptors of the best agreement with any of `model`'s shapes,
  // 1 - |a - b| / (|a| + |b|), in [0, 1].
  double ShapeSimilarity(const ContourFeatures& features, const StereoClassModel& model) const;

  Params params_;
  StereoMeasurer measurer_;
  ColourSegmenter prefilter_;
  ContourDescriptors descriptors_;
};

}  // namespace silhouette
