// The ModelStore on one SQLite database (schema and its versions: sqlite_store.cc).
// One connection, in WAL mode so readers in other processes never block the writer,
// with foreign keys on (deleting a class cascades to its examples and models). Every
// write is one BEGIN IMMEDIATE transaction, rolled back on any error. Thread-safe: calls
// are serialised on the connection by a mutex; several stores (or processes) may open
// the same file, waiting up to `busy_timeout_ms` for each other's write lock.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model_store/model_store.h"

struct sqlite3;  // <sqlite3.h>, kept out of users' includes

namespace silhouette {

class SqliteStore : public ModelStore {
 public:
  // The schema version this code writes (PRAGMA user_version); older stores are migrated
  // forward on open, newer ones refused.
  static const int kSchemaVersion;

  struct Params {
    // How long a call waits for another connection's write lock before giving up with
    // Unavailable. Writes are short (one class's examples or one model), so seconds are
    // plenty; longer only hides a stuck writer from the caller.
    int busy_timeout_ms = 5000;
    Status Validate() const;
  };

  // Opens (creating if needed) the store at `path` (":memory:": a private in-memory
  // database) and migrates its schema forward in one transaction. InvalidArgument when
  // the file cannot be opened; DataLoss when it is not a SQLite database;
  // FailedPrecondition, leaving the file untouched, when it is another application's
  // database or has a schema newer than kSchemaVersion.
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path, const Params& params);
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path) {
    return Open(path, Params());
  }

  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  // ModelStore. Names (class names, example sources) must be non-empty, at most 128
  // bytes of UTF-8 without control characters, else InvalidArgument "class.name: ...".
  Result<ClassInfo> CreateClass(const std::string& name, const std::string& description) override;
  Result<std::vector<ClassInfo>> ListClasses() override;  // by name
  Result<ClassInfo> GetClass(const std::string& name) override;
  Status DeleteClass(const std::string& name) override;
  Result<std::vector<int64_t>> AddExamples(int64_t class_id,
                                           const std::vector<NewExample>& examples) override;
  Result<std::vector<StoredContour>> LoadContours(int64_t class_id) override;  // NotFound too
  Status AddFeatures(const std::vector<ContourFeature>& features) override;
  // InvalidArgument for a model without descriptors, with a descriptor twice, or with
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

  // Example sources come back as stored; contour ids are this store's.
  Result<ClassBundle> ExportClass(const std::string& name) override;
  Result<ClassInfo> ImportClass(const ClassBundle& bundle) override;

  Status BackupTo(const std::string& path) override;
  Status RestoreFrom(const std::string& path) override;  // moves ChangeGeneration on
  // Shared by every process that opens the file; leases expire by this machine's clock.
  Result<int64_t> ChangeGeneration() override;
  Status AcquireTrainingLease(int64_t class_id, const std::string& owner, int64_t ttl_ms) override;
  Status ReleaseTrainingLease(int64_t class_id, const std::string& owner) override;

  // PRAGMA integrity_check and foreign_key_check; DataLoss listing the first problems.
  Status CheckIntegrity();

 private:
  // kWrite changes content and bumps store_generation; kLease writes without bumping.
  enum class Transaction { kRead, kWrite, kLease };

  SqliteStore(sqlite3* db, std::string path);
  // Connection settings, header checks, WAL, migrations (Open's work after opening).
  Status Setup(const Params& params);
  Status Migrate();  // REQUIRES: mu_ held

  // Runs `body` inside BEGIN IMMEDIATE ... COMMIT (kWrite, kLease: takes the write lock up front,
  // so two writers never deadlock upgrading) or BEGIN ... COMMIT (kRead: one snapshot for
  // a read of several statements). Rolls back when `body` or COMMIT fails.
  // REQUIRES: mu_ held.
  Status InTransaction(Transaction kind, const std::function<Status()>& body);

  // The bodies of the calls above, run inside a transaction InTransaction opened, so
  // that ExportClass reads and ImportClass writes in one. REQUIRES: mu_ held, inside a
  // transaction; arguments validated.
  Result<int64_t> CreateClassIn(const std::string& name, const std::string& description);
  Status AddExamplesIn(int64_t class_id, const std::vector<NewExample>& examples,
                       std::vector<int64_t>* ids);
  Status AddStereoExamplesIn(int64_t class_id, const std::vector<StereoExample>& examples,
                             std::vector<int64_t>* ids);
  // `svm_yaml`: internal::SerializeSvms(model).
  Result<int64_t> SaveModelIn(const ClassModel& model, const std::vector<std::string>& svm_yaml);
  Result<std::vector<StoredContour>> LoadContoursIn(int64_t class_id);
  Result<std::vector<StereoSignature>> LoadStereoSignaturesIn();
  Result<std::vector<ClassModel>> LoadActiveModelsIn();

  const std::string path_;
  // Guards db_ and everything done through it (statements live only inside a call).
  // SQLite connections must not be used by two threads at once; one mutex keeps each
  // call's statements and its transaction together.
  std::mutex mu_;
  sqlite3* db_;  // GUARDED_BY(mu_); owned, closed by the destructor
};

// ModelStore's factory (model_store.h) is SqliteStore::Open with default Params.

}  // namespace silhouette
