// Persistence of object classes, their training examples and trained models
// (after LevelDB's Env: an interface, so tests and other back ends can swap it).
// Every mutating call is atomic: it either happens completely or leaves the store as it
// was. Implementations are thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/core/result.h"
#include "silhouette/descriptors/descriptor_kind.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

struct ClassInfo {
  int64_t id = 0;
  std::string name;
  std::string description;
  int64_t created_unix_ms = 0;
  int64_t active_version = 0;  // 0: never trained
  double active_cv_auc = 0;    // mean CV AUC of the active model's descriptors
  // The active model's calibration (CombinedCalibration): the false-positive rate per
  // candidate it was set for (0: uncalibrated) and the recall expected at it.
  double active_target_fp_rate = 0;
  double active_expected_recall = 0;
  int num_examples = 0;
  int num_positive_contours = 0;
  int num_negative_contours = 0;
  int num_stereo_examples = 0;  // labelled stereo pairs (AddStereoExamples)
};

// One contour of a training example, with the raw features computed so far, so that a
// class can be retrained (and new descriptors added) without the scans.
struct StoredContour {
  int64_t id = 0;  // set by LoadContours; AddExamples assigns it
  // The example (scan) it belongs to; set by LoadContours. Its training views share it.
  int64_t example_id = 0;
  int view_index = 0;
  bool positive = false;
  std::vector<cv::Point> points;
  std::map<DescriptorKind, FeatureVector> features;
};

// A descriptor's feature of a stored contour, computed after the contour was stored
// (a descriptor added to the library or to a class later).
struct ContourFeature {
  int64_t contour_id = 0;
  DescriptorKind kind = DescriptorKind::kEigenCss;
  FeatureVector vector;
};

struct NewExample {
  // "scan" or "silhouette" (a free-form tag shown to users).
  std::string source;
  std::vector<StoredContour> contours;
};

// Everything a store holds of one class, to move it to another store ( export /
// import of a class's model as a file). Contours keep their features; ids are the
// exporting store's and are not kept by an import.
struct ClassBundle {
  std::string name;
  std::string description;
  std::vector<NewExample> examples;            // oldest first, their contours in order
  std::vector<StereoExample> stereo_examples;  // oldest first
  std::optional<ClassModel> model;             // the active model; none: never trained
  int64_t exported_version = 0;                // its version in the exporting store
};

// One stored version of a class's model, for listing and rolling back.
struct ModelVersion {
  ClassModel model;  // its descriptors (SVMs, eigenspaces) and calibration
  int64_t created_unix_ms = 0;
  bool active = false;
};

class ModelStore {
 public:
  virtual ~ModelStore() = default;

  // AlreadyExists when the name is taken; InvalidArgument for an empty/oversized name.
  virtual Result<ClassInfo> CreateClass(const std::string& name,
                                        const std::string& description) = 0;
  virtual Result<std::vector<ClassInfo>> ListClasses() = 0;
  // NotFound when absent.
  virtual Result<ClassInfo> GetClass(const std::string& name) = 0;
  // Deletes the class with its examples and models. NotFound when absent.
  virtual Status DeleteClass(const std::string& name) = 0;

  // Adds examples to a class in one transaction; returns their ids. NotFound for an
  // unknown class id.
  virtual Result<std::vector<int64_t>> AddExamples(int64_t class_id,
                                                   const std::vector<NewExample>& examples) = 0;
  // All stored contours of one class.
  virtual Result<std::vector<StoredContour>> LoadContours(int64_t class_id) = 0;
  // Keeps features of stored contours, in one transaction. A (contour, descriptor) pair
  // already stored keeps its stored vector. NotFound for an unknown contour id;
  // InvalidArgument for an unknown descriptor or an empty or non-finite vector.
  virtual Status AddFeatures(const std::vector<ContourFeature>& features) = 0;

  // Stores `model` as the class's next version and makes it active, in one
  // transaction; returns the version. NotFound for an unknown class.
  virtual Result<int64_t> SaveModel(const ClassModel& model) = 0;
  // The active model of every trained class.
  virtual Result<std::vector<ClassModel>> LoadActiveModels() = 0;

  // Model versions (a training saves the next one and makes it active):
  // every stored version of the class, oldest first, read in one snapshot. NotFound for
  // an unknown class; DataLoss as LoadActiveModels.
  virtual Result<std::vector<ModelVersion>> ListVersions(int64_t class_id) = 0;
  // Makes the stored `version` the class's active one (a rollback or roll-forward), in
  // one transaction; ChangeGeneration moves. NotFound for an unknown class or a version
  // that is not stored (never trained, or removed by PruneVersions).
  virtual Status ActivateVersion(int64_t class_id, int64_t version) = 0;
  // Retention: removes every version of the class but its `keep` newest and the active
  // one, in one transaction. Keeping the newest means a version number is never handed
  // out twice. InvalidArgument for keep < 1; NotFound for an unknown class.
  virtual Status PruneVersions(int64_t class_id, int keep) = 0;

  // Stereo pipeline (Byeon 2010): keeps what labelled stereo pairs gave a class, in one
  // transaction; returns their ids. A class may hold range examples and stereo examples
  // alike. NotFound for an unknown class; InvalidArgument naming the field for 0 or
  // more than 2 colour regions, colours outside [0, 255], a scale that is not positive
  // and finite, or a boundary of fewer than 3 points.
  virtual Result<std::vector<int64_t>> AddStereoExamples(
      int64_t class_id, const std::vector<StereoExample>& examples) = 0;
  // Every class with at least one stereo example, by class id, examples oldest first.
  virtual Result<std::vector<StereoSignature>> LoadStereoSignatures() = 0;

  // Online backup: a consistent copy of the whole store in a new file at
  // `path`, taken while the store serves (SQLite's backup API). InvalidArgument when
  // `path` exists or cannot be written (no partial file is left).
  virtual Status BackupTo(const std::string& path) = 0;
  // Replaces the whole store by the backup at `path`, online, in one step. The file is
  // checked first (a silhouette store, not newer than this program's schema,
  // integrity_check and foreign_key_check clean); otherwise InvalidArgument and nothing
  // changes. An older schema is migrated after the copy.
  virtual Status RestoreFrom(const std::string& path) = 0;

  // Everything of the class `name`, read in one snapshot. NotFound when absent.
  virtual Result<ClassBundle> ExportClass(const std::string& name) = 0;
  // Creates the class `bundle.name` with the bundle's examples, stereo examples and
  // model (which becomes its version 1 and active), in one transaction: all of it or
  // nothing. AlreadyExists when the name is taken; InvalidArgument naming the field as
  // the single calls would (the name, "examples[i]...", "model...").
  virtual Result<ClassInfo> ImportClass(const ClassBundle& bundle) = 0;

  // Scale-out: a number that changes whenever a change to classes, examples,
  // models or stereo examples is committed, by this store or by another process or
  // replica sharing the database, so a server can poll it and reload what it serves.
  // Only comparable with earlier values of the same database; leases do not change it.
  virtual Result<int64_t> ChangeGeneration() = 0;

  // Training lease: at most one holder (a replica, named by `owner`) trains a
  // class at a time. Takes the lease of `class_id` for `ttl_ms` when it is free, expired
  // or already `owner`'s (then it is renewed); FailedPrecondition naming the holder when
  // another owner holds it; NotFound for an unknown class. The lease of a replica that
  // died expires; deleting the class drops it.
  virtual Status AcquireTrainingLease(int64_t class_id, const std::string& owner,
                                      int64_t ttl_ms) = 0;
  // Gives the lease up; does nothing when `owner` does not hold it.
  virtual Status ReleaseTrainingLease(int64_t class_id, const std::string& owner) = 0;
};

// Opens (creating if needed) a SQLite store at `path` (":memory:" for tests), applying
// schema migrations. InvalidArgument / DataLoss naming the path when it cannot.
Result<std::unique_ptr<ModelStore>> OpenSqliteStore(const std::string& path);

// Opens the store at `location`: a PostgreSQL store (postgres_store.h, default Params)
// when it is a libpq URI starting with "postgresql://" or "postgres://", else the SQLite
// store at that path (OpenSqliteStore). Errors as those two factories'.
Result<std::unique_ptr<ModelStore>> OpenModelStore(const std::string& location);
// Whether OpenModelStore takes `location` for a PostgreSQL URI.
bool IsPostgresLocation(const std::string& location);
// `location` fit for logs: a URI's password (user:password@ or a password= query
// parameter) replaced by "***"; a SQLite path as it is.
std::string LocationForLogs(const std::string& location);

}  // namespace silhouette
