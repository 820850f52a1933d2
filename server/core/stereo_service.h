// The stereo half of the service core (Byeon 2010), apart from the network
// front end: labelled stereo pairs become a class's stereo examples (colour descriptor,
// 3D scale, outline) in the model store, and recognition runs the library's
// StereoRecogniser over the prepared models of the registry. The same class table as
// the range pipeline: one object may have range and stereo examples. Knows nothing of
// gRPC. Thread-safe.
#pragma once

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "server/core/class_statistics.h"
#include "server/core/model_registry.h"
#include "silhouette/stereo/recognise/stereo_example_maker.h"
#include "silhouette/stereo/recognise/stereo_recogniser.h"

namespace silhouette {

class StereoService {
 public:
  struct Params {
    StereoExampleMaker::Params examples;
    // The recogniser's Params; `rule` is the default when a request names none
    // (fused: ours, the target rule).
    StereoRecogniser::Params recogniser;
    // Largest number of pairs in one AddStereoExamples call (each is measured in full
    // before anything is stored).
    int max_examples_per_call = 64;
  };

  // A labelled training pair: the object marked by a mask over the left image, or a box.
  struct TrainingPair {
    StereoPair pair;
    cv::Mat mask;                 // CV_8UC1, nonzero = object; empty when `box` is set
    std::optional<cv::Rect> box;  // left image
  };

  struct AddSummary {
    std::vector<int64_t> example_ids;
    std::vector<StereoExample> examples;  // as measured and stored
    double class_scale_m = 0;             // the class's trainD afterwards (0: none)
    double class_silhouette_scale_m = 0;  // its median silhouette scale afterwards
  };

  struct Recognition {
    StereoRecognition result;
    // The models it ran against (candidates index into it), kept alive with it.
    std::vector<StereoClassModel> models;
    StereoRule rule = StereoRule::kFused;
  };

  // `store` (and `statistics`, when given: every recognition is recorded there) must
  // outlive the service.
  StereoService(ModelStore* store, const Params& params, ClassStatistics* statistics = nullptr);

  // Prepares every class's stored stereo examples into the registry.
  Status Load();

  // Measures every pair, then stores all of them, or nothing: InvalidArgument naming
  // "examples[i]" (with the stage's message) when a pair cannot be measured, NotFound
  // for an unknown class.
  Result<AddSummary> AddExamples(const std::string& class_name,
                                 const std::vector<TrainingPair>& pairs);

  // Recognises against `class_names` (empty: every class with stereo examples).
  // NotFound for an unknown class, FailedPrecondition for a class without stereo
  // examples or when there are none at all; the recogniser's errors.
  // `count`: recorded in the statistics (false: the warm-up's).
  Result<Recognition> Recognize(const StereoPair& pair, const std::vector<std::string>& class_names,
                                std::optional<StereoRule> rule, bool count = true);

  // The prepared model of a class, or nullptr when it has no stereo example.
  std::shared_ptr<const StereoClassModel> Model(int64_t class_id) const;
  // Drops a deleted class from the registry.
  void Forget(int64_t class_id) { registry_.Remove(class_id); }

 private:
  Result<std::shared_ptr<const StereoClassModel>> Reload(int64_t class_id);

  Params params_;
  ModelStore* store_;
  ClassStatistics* statistics_;  // may be null
  StereoExampleMaker maker_;
  StereoRecogniser thesis_, fused_;  // the two rules, built once (descriptor bases)
  ModelRegistry<StereoClassModel> registry_;
  std::mutex add_mu_;  // one AddExamples at a time: store and registry change together
};

}  // namespace silhouette
