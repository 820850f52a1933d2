// The service's core, apart from the network front end (after Triton's split): class
// administration, example ingestion, training and recognition over the library, the
// model store and the model registry. Knows nothing of gRPC; the gRPC services only
// translate messages to these calls. Thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "server/core/class_statistics.h"
#include "server/core/example_marking.h"
#include "server/core/model_registry.h"
#include "server/core/stereo_service.h"
#include "silhouette/classify/class_trainer.h"
#include "silhouette/classify/combined_calibration.h"
#include "silhouette/contours/contour_augmentation.h"
#include "silhouette/detect/detector.h"
#include "silhouette/detect/example_labeller.h"

namespace silhouette {

class ServiceCore {
 public:
  struct Params {
    Detector::Params detector;
    // Views and labelling thresholds for training scans (paper: three views).
    ExampleLabeller::Params labeller;
    ClassTrainer::Params trainer;
    // The threshold of each class's combined vote, chosen on the training's held-out
    // margins for a false-positive rate per candidate; target_fp_rate 0: margin 0.
    CombinedCalibrationParams calibration;
    // Variants of each positive (mirrored, cut from below and above) trained beside it.
    ContourAugmentationParams augmentation;
    // Descriptors trained when a request names none: all six, for the paper's
    // combination c7.
    std::vector<DescriptorKind> default_descriptors = AllDescriptors();
    // Largest number of examples in one AddExamples call.
    int max_examples_per_call = 256;
    // The stereo pipeline (Byeon 2010).
    StereoService::Params stereo;
    // Scale-out: the name this server holds training leases under, unique
    // among the replicas sharing a store and kept across restarts (main: the host
    // name, a pod's name in Kubernetes), so a server restarted after a crash takes
    // back the lease it held instead of waiting for it to expire.
    std::string replica_id = "silhouette";
    // How long a training lease lasts unless renewed; a training renews it from its
    // progress reports every third of this. A replica that died mid-training frees its
    // classes after this long.
    int64_t training_lease_ms = 60 * 1000;
    // Retention: model versions kept per class after each training, the newest ones
    // (the active one is kept besides, when a rollback made an older one active). 10: a
    // rollback reaches back ten trainings, and a version of six descriptors takes
    // ~0.1-2 MB of SVM rows, so a class keeps at most a few tens of MB.
    int keep_versions = 10;
  };

  // One example: a scan with its objects marked (AddExamples resolves the marking into
  // the points, example_marking.h), or a silhouette image.
  struct Example {
    bool is_silhouette = false;
    Scan scan;
    Marking marking;  // box, indices, instances, labels or mask
    // The scan cell of each point as the client numbered them, which indices and
    // labels count in (-1: no cell); empty: point i is cell i.
    std::vector<int> cell_of_point;
    std::vector<Eigen::Isometry3d> views;  // empty: params.labeller.views
    cv::Mat1b silhouette;                  // nonzero = object
  };

  struct AddSummary {
    std::vector<int64_t> example_ids;
    int positives = 0;
    int negatives = 0;
  };

  // Whether a training takes other classes' positives as extra negatives, so classes
  // learn to tell each other apart, not only the background.
  enum class OtherClassNegatives {
    kNone,
    // Those of every class but the ones of the same kind of object (a second person
    // class), whose positives the class's own first model takes for its own
    // (class_fitting.h): the default, so registering "pedestrian" beside "person" does
    // not teach it to reject persons.
    kDistinct,
    kAll,
  };

  struct TrainOptions {
    // Empty: params.default_descriptors.
    std::vector<DescriptorKind> descriptors;
    // Unset: params.calibration's; 0: the paper's margin 0.
    std::optional<double> target_fp_rate = std::nullopt;
    OtherClassNegatives other_classes = OtherClassNegatives::kDistinct;
  };

  struct TrainSummary {
    ClassModel model;
    double duration_ms = 0;
    std::vector<std::string> negative_classes;  // whose positives were negatives
    struct SameKind {
      std::string name;
      double share = 0;  // of its positives the class's own model took for its own
    };
    std::vector<SameKind> same_kind_classes;  // left out as negatives (kDistinct)
    // Removing the versions beyond keep_versions: not OK leaves them for the next
    // training to remove (the new model is saved and served either way).
    Status retention;
  };

  using Progress = std::function<void(double fraction, const std::string& stage)>;

  ServiceCore(std::unique_ptr<ModelStore> store, Params params);

  // Loads every active model and every stereo signature from the store.
  Status LoadModels();
  // One recognition of warm_up.h's scan with every range model and of its stereo pair
  // with every stereo model (before the server reports SERVING). Returns how many models
  // ran; errors: a recognition failed.
  Result<int> WarmUp();
  // Reloads them when the store's change generation moved since the last load: a model
  // trained, a class deleted or stereo examples added by another replica sharing the
  // store. Called by the server's poller; cheap when nothing changed.
  Status RefreshIfChanged();

  Result<ClassInfo> CreateClass(const std::string& name, const std::string& description);
  Result<std::vector<ClassInfo>> ListClasses();
  Result<ClassInfo> GetClass(const std::string& name);
  // The active model of a class, or nullptr when it was never trained.
  std::shared_ptr<const ClassModel> ActiveModel(int64_t class_id) const;
  Status DeleteClass(const std::string& name);

  // Resolves every scan's marking (refusing a bad one first, before any labelling),
  // then labels every example's contours and stores them with their features, all or
  // nothing. InvalidArgument naming the example: a bad marking ("examples[i].scan.mask:
  // ...", MarkCells) or one that yields no positive contour ("examples[i]: ...");
  // NotFound for an unknown class.
  Result<AddSummary> AddExamples(const std::string& class_name,
                                 const std::vector<Example>& examples);

  // Trains the class from its stored examples, saves the model as a new version and
  // swaps it in. The previous model stays active on any failure. FailedPrecondition
  // when there are too few examples or the class is already being trained, here or by
  // another replica (the store's training lease).
  // InvalidArgument for a target_fp_rate outside [0, 1).
  Result<TrainSummary> Train(const std::string& class_name, const TrainOptions& options,
                             const Progress& progress = {});

  // Every stored model version of the class, oldest first (at most keep_versions and
  // the active one). NotFound for an unknown class.
  Result<std::vector<ModelVersion>> ListVersions(const std::string& class_name);
  // Makes a stored version the class's active one (roll back or forward) and serves it
  // at once, swapped in as a training's model is: a request keeps the model set it
  // started with, none fails. NotFound for an unknown class or a version not stored.
  Result<ClassInfo> ActivateVersion(const std::string& class_name, int64_t version);

  // Recognises with the active models of `class_names` (empty = all trained classes).
  // NotFound for an unknown class, FailedPrecondition for an untrained one.
  Result<Recognition> Recognize(const Scan& scan, const Detector::Options& options,
                                const std::vector<std::string>& class_names,
                                const Detector::CancelCheck& cancel = {});

  // Online backup of the whole store into a new file (ModelStore::BackupTo).
  Status BackupStore(const std::string& path);
  // Replaces the store by a backup (ModelStore::RestoreFrom), then serves its models:
  // requests keep their snapshot of the old ones until they finish.
  Status RestoreStore(const std::string& path);

  // Export / import of one class as a file: the file is a silhouette SQLite
  // store holding that class alone (examples with their features, stereo examples, the
  // active model), whatever kind of store the server runs on. InvalidArgument when
  // `path` exists; NotFound for an unknown class.
  Status ExportClass(const std::string& name, const std::string& path);
  // Adds the only class of the file at `path` (one ExportClass wrote) under `rename`
  // (empty: its name in the file), all or nothing, and serves its model at once. Opening
  // the file may write to it (schema setup, migration of an older file): pass a copy the
  // caller owns (a ScratchFile), never a user's or an installed file.
  // InvalidArgument naming the file when it is not a store or holds not exactly one
  // class; AlreadyExists when the name is taken.
  Result<ClassInfo> ImportClass(const std::string& path, const std::string& rename);

  // How each class's models were used since the server started (client recognitions).
  std::vector<ClassStatistics::Entry> Statistics() const { return statistics_.Snapshot(); }

  const Params& params() const { return params_; }
  StereoService& stereo() { return stereo_; }

 private:
  Status LoadModelsLocked();  // REQUIRES: swap_mu_ held
  // `marked`: the instance of each scan cell (MarkCells); unused for a silhouette.
  Result<std::vector<std::pair<StoredContour, bool>>> ContoursOf(const Example& example,
                                                                 const std::vector<uint8_t>& marked,
                                                                 const std::string& field) const;

  Params params_;
  std::unique_ptr<ModelStore> store_;
  ModelRegistry<ClassModel> registry_;
  ClassStatistics statistics_;
  StereoService stereo_;  // uses store_ and statistics_; declared after them
  Detector detector_;     // also the segmenter and descriptors of training examples
  ExampleLabeller labeller_;

  std::mutex training_mu_;      // guards training_
  std::set<int64_t> training_;  // classes being trained now

  // Held while a store write that changes what is served and the registry swap after it
  // happen, and over a whole reload, so a reload that read the store before a training
  // saved its model never swaps the older models back in after it.
  std::mutex swap_mu_;
  int64_t loaded_generation_ = -1;  // GUARDED_BY(swap_mu_); the store's at the last load
};

}  // namespace silhouette
