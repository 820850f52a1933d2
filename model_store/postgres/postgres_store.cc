// PostgresStore. The schema and its migrations: pg_schema.cc; the rows of classes,
// examples, models and stereo examples: pg_class_rows.h, pg_contour_rows.h,
// pg_model_rows.h, pg_stereo_rows.h. Timestamps (created_unix_ms, lease expiry) come
// from the database's clock, so replicas on machines with skewed clocks agree.
#include "model_store/postgres/postgres_store.h"

#include <utility>

#include "model_store/class_bundle.h"
#include "model_store/model_rows.h"
#include "model_store/postgres/pg_class_rows.h"
#include "model_store/postgres/pg_connection.h"
#include "model_store/postgres/pg_contour_rows.h"
#include "model_store/postgres/pg_model_rows.h"
#include "model_store/postgres/pg_schema.h"
#include "model_store/postgres/pg_stereo_rows.h"
#include "model_store/validation.h"

namespace silhouette {
namespace {

using internal::ClassFilter;
using internal::ClassMustExist;
using internal::PgConnection;
using internal::PgParams;
using internal::PgResult;
using internal::QueryClasses;

// Leases are for training runs of minutes; a year bounds the arithmetic far from overflow.
constexpr int64_t kMaxLeaseTtlMs = 365LL * 24 * 3600 * 1000;

}  // namespace

const int PostgresStore::kSchemaVersion = internal::kPgSchemaVersion;

Status PostgresStore::Params::Validate() const {
  if (connect_timeout_s < 0) return Status::InvalidArgument("connect_timeout_s: negative");
  if (lock_timeout_ms < 0) return Status::InvalidArgument("lock_timeout_ms: negative");
  if (application_name.size() > 63) {
    return Status::InvalidArgument("application_name: longer than 63 bytes");
  }
  for (const char c : application_name) {
    if (c < 0x20 || c > 0x7e) {
      return Status::InvalidArgument("application_name: only printable ASCII");
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<PostgresStore>> PostgresStore::Open(const std::string& conninfo,
                                                           const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (conninfo.empty()) return Status::InvalidArgument("PostgreSQL conninfo: empty");
  // Our defaults come before dbname, whose expansion (the conninfo) overrides them;
  // client_encoding comes after: the store sends and expects UTF-8.
  SILHOUETTE_ASSIGN_OR_RETURN(
      PgConnection conn,
      PgConnection::Connect(
          {"connect_timeout", "application_name", "options", "dbname", "client_encoding"},
          {std::to_string(params.connect_timeout_s), params.application_name,
           "-c lock_timeout=" + std::to_string(params.lock_timeout_ms), conninfo, "UTF8"}));
  const std::string where = "model store (" + conn.Describe() + ")";
  SILHOUETTE_ASSIGN_OR_RETURN(std::unique_ptr<internal::RowCarrier> carrier,
                              internal::RowCarrier::Open());
  std::unique_ptr<PostgresStore> store(
      new PostgresStore(std::make_unique<PgConnection>(std::move(conn)), std::move(carrier)));
  {
    std::lock_guard<std::mutex> lock(store->mu_);
    const Status migrated = store->Migrate();
    if (!migrated.ok()) return migrated.WithPrefix(where);
  }
  return Result<std::unique_ptr<PostgresStore>>(std::move(store));
}

PostgresStore::PostgresStore(std::unique_ptr<PgConnection> conn,
                             std::unique_ptr<internal::RowCarrier> carrier)
    : conn_(std::move(conn)), carrier_(std::move(carrier)) {}

PostgresStore::~PostgresStore() = default;

Status PostgresStore::Migrate() {
  return InTransaction(Transaction::kLease, [&] { return internal::MigratePgSchema(*conn_); });
}

template <typename Body>
Status PostgresStore::InTransaction(Transaction kind, const Body& body) {
  const char* begin =
      kind == Transaction::kRead ? "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY" : "BEGIN";
  bool reconnected = false;
  if (conn_->broken()) {
    SILHOUETTE_RETURN_IF_ERROR(conn_->Reset());
    reconnected = true;
  }
  Result<PgResult> begun = conn_->Exec(begin);
  if (!begun.ok() && conn_->broken() && !reconnected) {
    // A connection cut while idle shows only when used: reconnect once, nothing is lost.
    SILHOUETTE_RETURN_IF_ERROR(conn_->Reset());
    begun = conn_->Exec(begin);
  }
  if (!begun.ok()) return begun.status();
  Status status;
  // First, so content writes of all replicas queue on this row one after the other.
  if (kind == Transaction::kWrite) {
    status = conn_->Exec("UPDATE store_generation SET value = value + 1").status();
  }
  if (status.ok()) status = body();
  // Delivered to listeners when (and only if) the transaction commits.
  if (status.ok() && kind == Transaction::kWrite) {
    status = conn_->Exec("NOTIFY silhouette_models").status();
  }
  if (status.ok()) {
    status = conn_->Exec("COMMIT").status();
    if (!status.ok() && conn_->broken() && kind != Transaction::kRead) {
      return Status(StatusCode::kUnavailable,
                    status.message() + "; COMMIT was sent, the change may or may not be stored");
    }
  }
  // ROLLBACK's own error would hide the one that matters.
  if (!status.ok() && !conn_->broken() && conn_->in_transaction()) {
    (void)conn_->Exec("ROLLBACK");
  }
  return status;
}

// ---- classes ---------------------------------------------------------------------------

Result<ClassInfo> PostgresStore::CreateClass(const std::string& name,
                                             const std::string& description) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateDescription(description));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(name, description));
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(*conn_, ClassFilter::kById, id, ""));
    return Status::Ok();
  }));
  if (created.size() != 1) return Status::Internal("class '" + name + "' vanished on creation");
  return created.front();
}

Result<int64_t> PostgresStore::CreateClassIn(const std::string& name,
                                             const std::string& description) {
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, conn_->NowUnixMs(true));
  PgParams row;
  row.AddText(name);
  row.AddText(description);
  row.AddInt(now);
  // The UNIQUE constraint decides, so two replicas cannot both create the name.
  Result<PgResult> inserted = conn_->Exec(
      "INSERT INTO classes (name, description, created_unix_ms, active_version) "
      "VALUES ($1, $2, $3, 0) RETURNING id",
      row);
  if (inserted.status().code() == StatusCode::kAlreadyExists) {
    return Status::AlreadyExists("class.name: '" + name + "' already exists");
  }
  if (!inserted.ok()) return inserted.status();
  return inserted->Int(0, 0);
}

Result<std::vector<ClassInfo>> PostgresStore::ListClasses() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> out;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(out, QueryClasses(*conn_, ClassFilter::kAll, 0, ""));
    return Status::Ok();
  }));
  return out;
}

Result<ClassInfo> PostgresStore::GetClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> found;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(found, QueryClasses(*conn_, ClassFilter::kByName, 0, name));
    return Status::Ok();
  }));
  if (found.empty()) return Status::NotFound("class '" + name + "': not found");
  return found.front();
}

Status PostgresStore::DeleteClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    PgParams params;
    params.AddText(name);
    // Counts the class row only; its examples, models and lease go by ON DELETE CASCADE.
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult r,
                                conn_->Exec("DELETE FROM classes WHERE name = $1", params));
    if (r.affected() == 0) return Status::NotFound("class '" + name + "': not found");
    return Status::Ok();
  });
}

// ---- examples and features -------------------------------------------------------------

Result<std::vector<int64_t>> PostgresStore::AddExamples(int64_t class_id,
                                                        const std::vector<NewExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateExamples(examples));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<int64_t> ids;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, true));
    return AddExamplesIn(class_id, examples, &ids);
  }));
  return ids;
}

Status PostgresStore::AddExamplesIn(int64_t class_id, const std::vector<NewExample>& examples,
                                    std::vector<int64_t>* ids) {
  ids->clear();
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, conn_->NowUnixMs(true));
  for (const NewExample& example : examples) {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id,
                                internal::InsertExample(*conn_, class_id, example, now));
    ids->push_back(id);
  }
  return Status::Ok();
}

Result<std::vector<StoredContour>> PostgresStore::LoadContours(int64_t class_id) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<StoredContour> contours;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, false));
    SILHOUETTE_ASSIGN_OR_RETURN(contours, internal::SelectContours(*conn_, class_id));
    return Status::Ok();
  }));
  return contours;
}

Status PostgresStore::AddFeatures(const std::vector<ContourFeature>& features) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateContourFeatures(features));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    for (size_t i = 0; i < features.size(); ++i) {
      PgParams id;
      id.AddInt(features[i].contour_id);
      SILHOUETTE_ASSIGN_OR_RETURN(const PgResult found,
                                  conn_->Exec("SELECT 1 FROM example_contours WHERE id = $1", id));
      if (found.rows() == 0) {
        return Status::NotFound("features[" + std::to_string(i) + "].contour_id: no contour " +
                                std::to_string(features[i].contour_id));
      }
      SILHOUETTE_RETURN_IF_ERROR(internal::InsertFeature(*conn_, features[i]));
    }
    return Status::Ok();
  });
}

// ---- models ----------------------------------------------------------------------------

Result<int64_t> PostgresStore::SaveModel(const ClassModel& model) {
  // Serialised before taking the lock: OpenCV's writer is the slow part.
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<std::string> svm_yaml,
                              internal::SerializeSvms(model));
  std::lock_guard<std::mutex> lock(mu_);
  int64_t version = 0;
  // One transaction: the new rows and the switch of active_version land together, so a
  // failed or interrupted save leaves the previous model active.
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(version, SaveModelIn(model, svm_yaml));
    return Status::Ok();
  }));
  return version;
}

Result<int64_t> PostgresStore::SaveModelIn(const ClassModel& model,
                                           const std::vector<std::string>& svm_yaml) {
  const std::string class_key = "class id " + std::to_string(model.class_id);
  PgParams id;
  id.AddInt(model.class_id);
  // The generation row the transaction took first orders concurrent saves of all
  // replicas, so MAX(version) + 1 cannot be handed out twice.
  SILHOUETTE_ASSIGN_OR_RETURN(
      const PgResult cls,
      conn_->Exec("SELECT name, (SELECT COALESCE(MAX(version), 0) + 1 FROM models "
                  "WHERE class_id = $1) FROM classes WHERE id = $1 FOR NO KEY UPDATE",
                  id));
  if (cls.rows() == 0) return Status::NotFound(class_key + ": not found");
  const std::string name = cls.Text(0, 0);
  if (!model.class_name.empty() && model.class_name != name) {
    return Status::InvalidArgument("model.class_name: '" + model.class_name +
                                   "' is not the name of " + class_key + " ('" + name + "')");
  }
  const int64_t version = cls.Int(0, 1);
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, conn_->NowUnixMs(true));
  for (size_t i = 0; i < model.descriptors.size(); ++i) {
    const DescriptorModel& d = model.descriptors[i];
    SILHOUETTE_ASSIGN_OR_RETURN(
        const PgParams row,
        carrier_->ModelParams(model.class_id, version, d, model.calibration, svm_yaml[i], now));
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult inserted,
                                conn_->Exec(internal::PgInsertModelSql(), row));
    if (!d.eigenspace) continue;
    SILHOUETTE_ASSIGN_OR_RETURN(const PgParams space,
                                carrier_->EigenspaceParams(inserted.Int(0, 0), *d.eigenspace));
    SILHOUETTE_RETURN_IF_ERROR(conn_->Exec(internal::PgInsertEigenspaceSql(), space).status());
  }
  PgParams activate;
  activate.AddInt(version);
  activate.AddInt(model.class_id);
  SILHOUETTE_RETURN_IF_ERROR(
      conn_->Exec("UPDATE classes SET active_version = $1 WHERE id = $2", activate).status());
  return version;
}

Result<std::vector<ClassModel>> PostgresStore::LoadActiveModels() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassModel> models;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(models, LoadActiveModelsIn());
    return Status::Ok();
  }));
  return models;
}

Result<std::vector<ClassModel>> PostgresStore::LoadActiveModelsIn() {
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult rows,
                              conn_->Exec(internal::PgSelectActiveModelsSql()));
  std::vector<ClassModel> models;
  for (int i = 0; i < rows.rows(); ++i) {
    SILHOUETTE_ASSIGN_OR_RETURN(internal::RowCarrier::ActiveModel row,
                                carrier_->DecodeActiveModel(rows, i));
    internal::AppendModelRow(row.head, std::move(row.model), &models);
  }
  return models;
}

Result<std::vector<ModelVersion>> PostgresStore::ListVersions(int64_t class_id) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ModelVersion> versions;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, false));
    PgParams id;
    id.AddInt(class_id);
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult rows,
                                conn_->Exec(internal::PgSelectVersionsSql(), id));
    for (int i = 0; i < rows.rows(); ++i) {
      SILHOUETTE_ASSIGN_OR_RETURN(internal::RowCarrier::ActiveModel row,
                                  carrier_->DecodeActiveModel(rows, i));
      internal::AppendVersionRow(row.head, std::move(row.model),
                                 rows.Int(i, internal::kVersionCreatedColumn),
                                 rows.Int(i, internal::kVersionActiveColumn), &versions);
    }
    return Status::Ok();
  }));
  return versions;
}

Status PostgresStore::ActivateVersion(int64_t class_id, int64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, true));
    PgParams params;
    params.AddInt(class_id);
    params.AddInt(version);
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult r,
                                conn_->Exec(internal::PgActivateVersionSql(), params));
    if (r.affected() == 0) return internal::VersionNotFound(class_id, version);
    return Status::Ok();
  });
}

Status PostgresStore::PruneVersions(int64_t class_id, int keep) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateKeepVersions(keep));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, true));
    PgParams params;
    params.AddInt(class_id);
    params.AddInt(keep);
    return conn_->Exec(internal::PgPruneVersionsSql(), params).status();
  });
}

// ---- stereo examples -------------------------------------------------------------------

Result<std::vector<int64_t>> PostgresStore::AddStereoExamples(
    int64_t class_id, const std::vector<StereoExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateStereoExamples(examples));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<int64_t> ids;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, true));
    return AddStereoExamplesIn(class_id, examples, &ids);
  }));
  return ids;
}

Status PostgresStore::AddStereoExamplesIn(int64_t class_id,
                                          const std::vector<StereoExample>& examples,
                                          std::vector<int64_t>* ids) {
  ids->clear();
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, conn_->NowUnixMs(true));
  for (const StereoExample& e : examples) {
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult inserted,
                                conn_->Exec(internal::kPgInsertStereoExampleSql,
                                            internal::StereoExampleParams(class_id, e, now)));
    ids->push_back(inserted.Int(0, 0));
  }
  return Status::Ok();
}

Result<std::vector<StereoSignature>> PostgresStore::LoadStereoSignatures() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<StereoSignature> out;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(out, LoadStereoSignaturesIn());
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<StereoSignature>> PostgresStore::LoadStereoSignaturesIn() {
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult rows,
                              conn_->Exec(internal::kPgSelectStereoExamplesSql));
  std::vector<StereoSignature> out;
  for (int i = 0; i < rows.rows(); ++i) {
    const int64_t class_id = rows.Int(i, 1);
    if (out.empty() || out.back().class_id != class_id) {
      out.push_back(StereoSignature{class_id, rows.Text(i, 2), {}});
    }
    SILHOUETTE_ASSIGN_OR_RETURN(StereoExample e, internal::DecodeStereoRow(rows, i));
    out.back().examples.push_back(std::move(e));
  }
  return out;
}

// ---- whole classes ---------------------------------------------------------------------

Result<ClassBundle> PostgresStore::ExportClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  ClassBundle bundle;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    bundle = ClassBundle{};
    SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<ClassInfo> found,
                                QueryClasses(*conn_, ClassFilter::kByName, 0, name));
    if (found.empty()) return Status::NotFound("class '" + name + "': not found");
    const ClassInfo& info = found.front();
    bundle.name = info.name;
    bundle.description = info.description;
    SILHOUETTE_ASSIGN_OR_RETURN(bundle.examples, internal::SelectExamples(*conn_, info.id));
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StereoSignature> stereo, LoadStereoSignaturesIn());
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassModel> models, LoadActiveModelsIn());
    internal::TakeClassParts(info.id, std::move(stereo), std::move(models), &bundle);
    return Status::Ok();
  }));
  return bundle;
}

Result<ClassInfo> PostgresStore::ImportClass(const ClassBundle& bundle) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<std::string> svm_yaml,
                              internal::PrepareImport(bundle));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(bundle.name, bundle.description));
    std::vector<int64_t> ids;
    SILHOUETTE_RETURN_IF_ERROR(AddExamplesIn(id, bundle.examples, &ids));
    SILHOUETTE_RETURN_IF_ERROR(AddStereoExamplesIn(id, bundle.stereo_examples, &ids));
    if (bundle.model) {
      ClassModel model = *bundle.model;
      model.class_id = id;
      model.class_name = bundle.name;
      SILHOUETTE_RETURN_IF_ERROR(SaveModelIn(model, svm_yaml).status());
    }
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(*conn_, ClassFilter::kById, id, ""));
    return Status::Ok();
  }));
  if (created.size() != 1)
    return Status::Internal("class '" + bundle.name + "' vanished on import");
  return created.front();
}

// ---- SQLite-only features, scale-out ---------------------------------------------------

Status PostgresStore::BackupTo(const std::string&) {
  return Status::Unimplemented(
      "backup: not available for a PostgreSQL store (a SQLite-only feature); back the "
      "database up with pg_dump");
}

Status PostgresStore::RestoreFrom(const std::string&) {
  return Status::Unimplemented(
      "restore: not available for a PostgreSQL store (a SQLite-only feature); restore a "
      "pg_dump backup with pg_restore");
}

Result<int64_t> PostgresStore::ChangeGeneration() {
  std::lock_guard<std::mutex> lock(mu_);
  int64_t generation = 0;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const PgResult r,
                                conn_->Exec("SELECT value FROM store_generation"));
    if (r.rows() != 1) return Status::DataLoss("store_generation: not one row");
    generation = r.Int(0, 0);
    return Status::Ok();
  }));
  return generation;
}

Status PostgresStore::AcquireTrainingLease(int64_t class_id, const std::string& owner,
                                           int64_t ttl_ms) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("lease.owner", owner));
  if (ttl_ms <= 0) return Status::InvalidArgument("lease.ttl_ms: must be positive");
  if (ttl_ms > kMaxLeaseTtlMs) return Status::InvalidArgument("lease.ttl_ms: more than a year");
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*conn_, class_id, true));
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, conn_->NowUnixMs(false));
    PgParams take;
    take.AddInt(class_id);
    take.AddText(owner);
    take.AddInt(now + ttl_ms);
    take.AddInt(now);
    // Takes a free or expired lease, or renews one's own, in one statement; a lease held
    // by another owner stays as it is and no row comes back.
    SILHOUETTE_ASSIGN_OR_RETURN(
        const PgResult taken,
        conn_->Exec("INSERT INTO training_leases AS l (class_id, owner, expires_unix_ms) "
                    "VALUES ($1, $2, $3) ON CONFLICT (class_id) DO UPDATE SET "
                    "owner = EXCLUDED.owner, expires_unix_ms = EXCLUDED.expires_unix_ms "
                    "WHERE l.owner = EXCLUDED.owner OR l.expires_unix_ms < $4 "
                    "RETURNING l.owner",
                    take));
    if (taken.rows() > 0) return Status::Ok();
    PgParams id;
    id.AddInt(class_id);
    SILHOUETTE_ASSIGN_OR_RETURN(
        const PgResult holder,
        conn_->Exec("SELECT owner FROM training_leases WHERE class_id = $1", id));
    return Status::FailedPrecondition(
        "class id " + std::to_string(class_id) + " is being trained by " +
        (holder.rows() > 0 ? "'" + holder.Text(0, 0) + "'" : "another server"));
  });
}

Status PostgresStore::ReleaseTrainingLease(int64_t class_id, const std::string& owner) {
  // Not a name the store would have given a lease to: there is nothing to release.
  if (!internal::ValidateName("lease.owner", owner).ok()) return Status::Ok();
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    PgParams params;
    params.AddInt(class_id);
    params.AddText(owner);
    return conn_->Exec("DELETE FROM training_leases WHERE class_id = $1 AND owner = $2", params)
        .status();
  });
}

}  // namespace silhouette
