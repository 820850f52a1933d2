// The ModelStore on a SQL database, written once for both back ends: every call is
// validated first (validation.h), then runs as one transaction on a SqlSession
// (sql_session.h), so it happens completely or not at all. The back ends (SqliteStore,
// PostgresStore) open their session, own their schema and its migrations, and add what
// only they can do (SQLite's online backup).
//
// Content writes (CreateClass, DeleteClass, AddExamples, AddFeatures, SaveModel,
// ActivateVersion, PruneVersions, AddStereoExamples, ImportClass) first increment the one
// row of `store_generation`, inside their transaction, which orders them one after the
// other across every process sharing the database; ChangeGeneration reads it. Training
// leases live in `training_leases`, timed by the session's clock; they never move the
// generation.
//
// Thread-safe: calls are serialised on the session by a mutex.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "model_store/sql/sql_session.h"

namespace silhouette {

class SqlStore : public ModelStore {
 public:
  ~SqlStore() override;
  SqlStore(const SqlStore&) = delete;
  SqlStore& operator=(const SqlStore&) = delete;

  // ModelStore. Names (class names, example sources, lease owners) must be non-empty, at
  // most 128 bytes of UTF-8 without control characters, else InvalidArgument
  // "class.name: ...".
  Result<ClassInfo> CreateClass(const std::string& name, const std::string& description) override;
  // By name, in byte order whatever the database's collation.
  Result<std::vector<ClassInfo>> ListClasses() override;
  Result<ClassInfo> GetClass(const std::string& name) override;
  Status DeleteClass(const std::string& name) override;
  Result<std::vector<int64_t>> AddExamples(int64_t class_id,
                                           const std::vector<NewExample>& examples) override;
  Result<std::vector<StoredContour>> LoadContours(int64_t class_id) override;  // NotFound too
  Status AddFeatures(const std::vector<ContourFeature>& features) override;
  // InvalidArgument for a model without descriptors, with a descriptor twice, with
  // non-finite numbers, and when model.class_name is set but is not the class's name.
  Result<int64_t> SaveModel(const ClassModel& model) override;
  // By class id; each model's descriptors by DescriptorKind. DataLoss naming the table,
  // row and column for a stored row that does not decode.
  Result<std::vector<ClassModel>> LoadActiveModels() override;
  Result<std::vector<ModelVersion>> ListVersions(int64_t class_id) override;
  Status ActivateVersion(int64_t class_id, int64_t version) override;
  Status PruneVersions(int64_t class_id, int keep) override;
  Result<std::vector<int64_t>> AddStereoExamples(
      int64_t class_id, const std::vector<StereoExample>& examples) override;
  // DataLoss naming the row for a stored example that does not decode.
  Result<std::vector<StereoSignature>> LoadStereoSignatures() override;
  // Example sources come back as stored; contour ids are this store's. ExportClass reads
  // one snapshot; ImportClass is one content write.
  Result<ClassBundle> ExportClass(const std::string& name) override;
  Result<ClassInfo> ImportClass(const ClassBundle& bundle) override;
  Result<int64_t> ChangeGeneration() override;
  // InvalidArgument for an owner that is not a valid name ("lease.owner: ...") or a ttl
  // outside 1 ms .. one year ("lease.ttl_ms: ..."); FailedPrecondition
  // "class id <id> is being trained by '<owner>'" when another owner holds it.
  Status AcquireTrainingLease(int64_t class_id, const std::string& owner, int64_t ttl_ms) override;
  Status ReleaseTrainingLease(int64_t class_id, const std::string& owner) override;

 protected:
  explicit SqlStore(std::unique_ptr<internal::SqlSession> session);

  // Runs `body` between the session's Begin and Commit: a content write (kWrite) bumps
  // the generation first; any error (of `body` or of COMMIT) rolls back.
  // REQUIRES: mu_ held.
  Status InTransaction(internal::Transaction kind, const std::function<Status()>& body);

  internal::SqlSession& session() { return *session_; }  // REQUIRES: mu_ held

  // Guards the session and everything done through it: a connection must not be used by
  // two threads at once, and one mutex keeps each call's statements and its transaction
  // together.
  std::mutex mu_;

 private:
  // The bodies of the calls above, run inside a transaction InTransaction opened, so
  // that ExportClass reads and ImportClass writes in one. REQUIRES: mu_ held, inside a
  // transaction; arguments validated.
  Result<int64_t> CreateClassIn(const std::string& name, const std::string& description);
  // The new rows' ids. REQUIRES: the class exists.
  Result<std::vector<int64_t>> AddExamplesIn(int64_t class_id,
                                             const std::vector<NewExample>& examples);
  Result<std::vector<int64_t>> AddStereoExamplesIn(int64_t class_id,
                                                   const std::vector<StereoExample>& examples);
  // `svm_yaml`: internal::SerializeSvms(model).
  Result<int64_t> SaveModelIn(const ClassModel& model, const std::vector<std::string>& svm_yaml);
  Result<std::vector<StereoSignature>> LoadStereoSignaturesIn();
  Result<std::vector<ClassModel>> LoadActiveModelsIn();
  // Runs `read` in one read-only snapshot. REQUIRES: mu_ not held.
  template <typename T>
  Result<T> ReadSnapshot(const std::function<Result<T>()>& read);
  // Runs `add` in a content write, after checking that the class exists (and locking it
  // against a concurrent delete). REQUIRES: mu_ not held.
  Result<std::vector<int64_t>> AddToClass(int64_t class_id,
                                          const std::function<Result<std::vector<int64_t>>()>& add);
  // The class named `name`, or NotFound "class '<name>': not found".
  Result<ClassInfo> OneClassIn(const std::string& name);

  std::unique_ptr<internal::SqlSession> session_;  // GUARDED_BY(mu_)
};

}  // namespace silhouette
