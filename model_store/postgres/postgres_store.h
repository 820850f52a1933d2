// The ModelStore on one PostgreSQL database (schema and its versions: pg_schema.cc),
// so that several server replicas share classes, examples and models. The same contract
// as SqliteStore (sqlite_store.h): the same validation and error messages, the same blob
// layout (blob_codec.h), the same model rows (model_rows.h).
//
// One libpq connection. Every write is one transaction (BEGIN ... COMMIT, ROLLBACK on
// any error); reads of several statements see one snapshot (REPEATABLE READ). Content
// writes (CreateClass, DeleteClass, AddExamples, AddFeatures, SaveModel,
// AddStereoExamples, ImportClass) first increment the one row of `store_generation`, which orders
// them one after the other across all replicas (as SQLite's BEGIN IMMEDIATE does), and
// send NOTIFY silhouette_models on commit; ChangeGeneration reads that counter. Training
// leases live in `training_leases`, timed by the database's clock so that replicas agree;
// they never move the generation.
//
// Thread-safe: calls are serialised on the connection by a mutex. When the connection
// is found broken at the start of a call (the server restarted, an idle connection was
// cut), the call reconnects once (PQreset) and goes on; Unavailable when that fails. A
// connection lost in the middle of a call makes that call Unavailable (a write's
// transaction is then rolled back by the server, unless COMMIT itself was lost: the
// message says so); the next call reconnects.
//
// BackupTo / RestoreFrom are SQLite features: Unimplemented here (use pg_dump and
// pg_restore, which copy a live database consistently).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model_store/model_store.h"

namespace silhouette {
namespace internal {
class PgConnection;
class RowCarrier;
}  // namespace internal

class PostgresStore : public ModelStore {
 public:
  // The schema version this code writes (schema_meta.version); older databases are
  // migrated forward on open, newer ones refused.
  static const int kSchemaVersion;

  // Connection settings. Each is a default: a setting given in the conninfo itself
  // (e.g. "...?connect_timeout=3") wins.
  struct Params {
    // Seconds libpq waits for the server when connecting or reconnecting; past it,
    // Unavailable. Long enough for a database failing over, short enough that a replica
    // with a dead database says so instead of hanging its RPCs. 0 waits forever.
    int connect_timeout_s = 10;
    // How long a write waits for a lock another replica holds (the generation row that
    // orders writes, a class being deleted) before giving up with Unavailable; the
    // PostgreSQL twin of SqliteStore::Params::busy_timeout_ms. 0 waits forever.
    int lock_timeout_ms = 5000;
    // Shown in pg_stat_activity, so an operator can tell the store's connections apart.
    std::string application_name = "silhouette";
    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  // Connects to `conninfo` (a libpq URI "postgresql://user@host:port/db" or "key=value"
  // string) and migrates the schema forward in one transaction, under a transaction-level
  // advisory lock, so replicas opening an empty database at once create it once.
  // Unavailable when the server cannot be reached; FailedPrecondition, leaving the
  // database untouched, when it holds tables of our names without being a silhouette
  // store, or has a schema newer than kSchemaVersion. Messages name database, host and
  // port, never the password.
  static Result<std::unique_ptr<PostgresStore>> Open(const std::string& conninfo,
                                                     const Params& params);
  static Result<std::unique_ptr<PostgresStore>> Open(const std::string& conninfo) {
    return Open(conninfo, Params());
  }

  ~PostgresStore() override;
  PostgresStore(const PostgresStore&) = delete;
  PostgresStore& operator=(const PostgresStore&) = delete;

  // ModelStore, as SqliteStore: names must be non-empty, at most 128 bytes of UTF-8
  // without control characters, else InvalidArgument "class.name: ...".
  Result<ClassInfo> CreateClass(const std::string& name, const std::string& description) override;
  // By name, in byte order (COLLATE "C", as SQLite compares), whatever the database's
  // collation.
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
  // DataLoss naming the table, row and column for a stored row that does not decode.
  Result<std::vector<ClassModel>> LoadActiveModels() override;
  Result<std::vector<ModelVersion>> ListVersions(int64_t class_id) override;
  Status ActivateVersion(int64_t class_id, int64_t version) override;
  Status PruneVersions(int64_t class_id, int keep) override;
  Result<std::vector<int64_t>> AddStereoExamples(
      int64_t class_id, const std::vector<StereoExample>& examples) override;
  Result<std::vector<StereoSignature>> LoadStereoSignatures() override;

  // Example sources come back as stored; contour ids are this store's. ExportClass reads
  // one snapshot; ImportClass is one content write.
  Result<ClassBundle> ExportClass(const std::string& name) override;
  Result<ClassInfo> ImportClass(const ClassBundle& bundle) override;

  // Unimplemented: pg_dump / pg_restore back up and restore a PostgreSQL store.
  Status BackupTo(const std::string& path) override;
  Status RestoreFrom(const std::string& path) override;

  Result<int64_t> ChangeGeneration() override;
  // InvalidArgument for an owner that is not a valid name ("lease.owner: ...") or a ttl
  // outside 1 ms .. one year ("lease.ttl_ms: ..."); FailedPrecondition
  // "class id <id> is being trained by '<owner>'" when another owner holds it.
  Status AcquireTrainingLease(int64_t class_id, const std::string& owner, int64_t ttl_ms) override;
  Status ReleaseTrainingLease(int64_t class_id, const std::string& owner) override;

 private:
  // kWrite: a content write, bumps the generation and notifies; kLease: a write that
  // does neither (leases, migrations); kRead: a read-only snapshot.
  enum class Transaction { kRead, kWrite, kLease };

  PostgresStore(std::unique_ptr<internal::PgConnection> conn,
                std::unique_ptr<internal::RowCarrier> carrier);
  Status Migrate();  // REQUIRES: mu_ held

  // Runs `body` inside BEGIN ... COMMIT, rolling back when `body` or COMMIT fails.
  // Reconnects once first when the connection is broken (or BEGIN finds it so).
  // REQUIRES: mu_ held.
  template <typename Body>
  Status InTransaction(Transaction kind, const Body& body);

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
  Result<std::vector<StereoSignature>> LoadStereoSignaturesIn();
  Result<std::vector<ClassModel>> LoadActiveModelsIn();

  // Guards conn_ and carrier_ and everything done through them: libpq connections must
  // not be used by two threads at once, and one mutex keeps each call's statements and
  // its transaction together.
  std::mutex mu_;
  std::unique_ptr<internal::PgConnection> conn_;   // GUARDED_BY(mu_)
  std::unique_ptr<internal::RowCarrier> carrier_;  // GUARDED_BY(mu_)
};

}  // namespace silhouette
