#include "model_store/sql/sql_store.h"

#include <utility>

#include "model_store/class_bundle.h"
#include "model_store/sql/class_rows.h"
#include "model_store/sql/contour_rows.h"
#include "model_store/sql/model_rows.h"
#include "model_store/sql/stereo_rows.h"
#include "model_store/validation.h"

namespace silhouette {
namespace {

using internal::ClassFilter;
using internal::ClassLock;
using internal::ClassMustExist;
using internal::QueryClasses;
using internal::SqlInt;
using internal::SqlRow;
using internal::SqlRows;
using internal::SqlText;
using internal::Transaction;

// Leases are for training runs of minutes; a year bounds the arithmetic far from overflow.
constexpr int64_t kMaxLeaseTtlMs = 365LL * 24 * 3600 * 1000;

}  // namespace

SqlStore::SqlStore(std::unique_ptr<internal::SqlSession> session) : session_(std::move(session)) {}

SqlStore::~SqlStore() = default;

Status SqlStore::InTransaction(Transaction kind, const std::function<Status()>& body) {
  SILHOUETTE_RETURN_IF_ERROR(session_->Begin(kind));
  Status status;
  // First, so that content writes of every process queue on this row one after another.
  if (kind == Transaction::kWrite) {
    status = session_->Execute("UPDATE store_generation SET value = value + 1", {}).status();
  }
  if (status.ok()) status = body();
  if (status.ok()) status = session_->Commit(kind);
  if (!status.ok()) session_->Rollback();
  return status;
}

template <typename T>
Result<T> SqlStore::ReadSnapshot(const std::function<Result<T>()>& read) {
  std::lock_guard<std::mutex> lock(mu_);
  T out{};
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(out, read());
    return Status::Ok();
  }));
  return out;
}

// ---- classes ---------------------------------------------------------------------------

Result<ClassInfo> SqlStore::CreateClass(const std::string& name, const std::string& description) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateDescription(description));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(name, description));
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(*session_, ClassFilter::Id(id)));
    return Status::Ok();
  }));
  if (created.size() != 1) return Status::Internal("class '" + name + "' vanished on creation");
  return created.front();
}

Result<int64_t> SqlStore::CreateClassIn(const std::string& name, const std::string& description) {
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, session_->NowUnixMs(true));
  // The UNIQUE constraint decides, so two processes cannot both create the name.
  Result<int64_t> id = internal::InsertReturningId(
      *session_,
      "INSERT INTO classes (name, description, created_unix_ms, active_version) "
      "VALUES (?1, ?2, ?3, 0) RETURNING id",
      {SqlText(name), SqlText(description), SqlInt(now)});
  if (id.status().code() == StatusCode::kAlreadyExists) {
    return Status::AlreadyExists("class.name: '" + name + "' already exists");
  }
  return id;
}

Result<std::vector<ClassInfo>> SqlStore::ListClasses() {
  return ReadSnapshot<std::vector<ClassInfo>>(
      [&] { return QueryClasses(*session_, ClassFilter::All()); });
}

Result<ClassInfo> SqlStore::OneClassIn(const std::string& name) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<ClassInfo> found,
                              QueryClasses(*session_, ClassFilter::Name(name)));
  if (found.empty()) return Status::NotFound("class '" + name + "': not found");
  return found.front();
}

Result<ClassInfo> SqlStore::GetClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  return ReadSnapshot<ClassInfo>([&] { return OneClassIn(name); });
}

Status SqlStore::DeleteClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    // Counts the class row only; its examples, models and lease go by ON DELETE CASCADE.
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t deleted,
        session_->Execute("DELETE FROM classes WHERE name = ?1", {SqlText(name)}));
    if (deleted == 0) return Status::NotFound("class '" + name + "': not found");
    return Status::Ok();
  });
}

// ---- examples and features -------------------------------------------------------------

Result<std::vector<int64_t>> SqlStore::AddToClass(
    int64_t class_id, const std::function<Result<std::vector<int64_t>>()>& add) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<int64_t> ids;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kForRows));
    SILHOUETTE_ASSIGN_OR_RETURN(ids, add());
    return Status::Ok();
  }));
  return ids;
}

Result<std::vector<int64_t>> SqlStore::AddExamples(int64_t class_id,
                                                   const std::vector<NewExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateExamples(examples));
  return AddToClass(class_id, [&] { return AddExamplesIn(class_id, examples); });
}

Result<std::vector<int64_t>> SqlStore::AddExamplesIn(int64_t class_id,
                                                     const std::vector<NewExample>& examples) {
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, session_->NowUnixMs(true));
  std::vector<int64_t> ids;
  for (const NewExample& example : examples) {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id,
                                internal::InsertExample(*session_, class_id, example, now));
    ids.push_back(id);
  }
  return ids;
}

Result<std::vector<StoredContour>> SqlStore::LoadContours(int64_t class_id) {
  return ReadSnapshot<std::vector<StoredContour>>([&]() -> Result<std::vector<StoredContour>> {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kNone));
    return internal::SelectContours(*session_, class_id);
  });
}

Status SqlStore::AddFeatures(const std::vector<ContourFeature>& features) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateContourFeatures(features));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    for (size_t i = 0; i < features.size(); ++i) {
      SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows found,
                                  session_->Query("SELECT 1 FROM example_contours WHERE id = ?1",
                                                  {SqlInt(features[i].contour_id)}));
      if (found.empty()) {
        return Status::NotFound("features[" + std::to_string(i) + "].contour_id: no contour " +
                                std::to_string(features[i].contour_id));
      }
      SILHOUETTE_RETURN_IF_ERROR(internal::InsertFeature(*session_, features[i]));
    }
    return Status::Ok();
  });
}

// ---- models ----------------------------------------------------------------------------

Result<int64_t> SqlStore::SaveModel(const ClassModel& model) {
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

Result<int64_t> SqlStore::SaveModelIn(const ClassModel& model,
                                      const std::vector<std::string>& svm_yaml) {
  const std::string class_key = "class id " + std::to_string(model.class_id);
  // The generation row the transaction took first orders concurrent saves of every
  // process, so MAX(version) + 1 cannot be handed out twice.
  const std::string select_class =
      std::string(
          "SELECT name, (SELECT COALESCE(MAX(version), 0) + 1 FROM models WHERE class_id = ?1) "
          "FROM classes WHERE id = ?1") +
      session_->dialect().lock_class_for_update;
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows cls,
                              session_->Query(select_class.c_str(), {SqlInt(model.class_id)}));
  if (cls.empty()) return Status::NotFound(class_key + ": not found");
  const std::string name = cls.front().Text(0);
  if (!model.class_name.empty() && model.class_name != name) {
    return Status::InvalidArgument("model.class_name: '" + model.class_name +
                                   "' is not the name of " + class_key + " ('" + name + "')");
  }
  const int64_t version = cls.front().Int(1);
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, session_->NowUnixMs(true));
  for (size_t i = 0; i < model.descriptors.size(); ++i) {
    const DescriptorModel& d = model.descriptors[i];
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t model_id,
        internal::InsertReturningId(*session_, internal::kInsertModelSql,
                                    internal::ModelParams(model.class_id, version, d,
                                                          model.calibration, svm_yaml[i], now)));
    if (!d.eigenspace) continue;
    SILHOUETTE_RETURN_IF_ERROR(session_
                                   ->Execute(internal::kInsertEigenspaceSql,
                                             internal::EigenspaceParams(model_id, *d.eigenspace))
                                   .status());
  }
  SILHOUETTE_RETURN_IF_ERROR(session_
                                 ->Execute("UPDATE classes SET active_version = ?1 WHERE id = ?2",
                                           {SqlInt(version), SqlInt(model.class_id)})
                                 .status());
  return version;
}

Result<std::vector<ClassModel>> SqlStore::LoadActiveModels() {
  return ReadSnapshot<std::vector<ClassModel>>([&] { return LoadActiveModelsIn(); });
}

Result<std::vector<ClassModel>> SqlStore::LoadActiveModelsIn() {
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows,
                              session_->Query(internal::kSelectActiveModelsSql, {}));
  std::vector<ClassModel> models;
  for (const SqlRow& row : rows) {
    SILHOUETTE_ASSIGN_OR_RETURN(const internal::ActiveModelRow head,
                                internal::ReadActiveModelRow(row));
    SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel descriptor, internal::DecodeModelRow(row));
    internal::AppendModelRow(head, std::move(descriptor), &models);
  }
  return models;
}

Result<std::vector<ModelVersion>> SqlStore::ListVersions(int64_t class_id) {
  return ReadSnapshot<std::vector<ModelVersion>>([&]() -> Result<std::vector<ModelVersion>> {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kNone));
    SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows,
                                session_->Query(internal::kSelectVersionsSql, {SqlInt(class_id)}));
    std::vector<ModelVersion> versions;
    for (const SqlRow& row : rows) {
      SILHOUETTE_ASSIGN_OR_RETURN(const internal::ActiveModelRow head,
                                  internal::ReadActiveModelRow(row));
      SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel descriptor, internal::DecodeModelRow(row));
      internal::AppendVersionRow(head, std::move(descriptor),
                                 row.Int(internal::kVersionCreatedColumn),
                                 row.Int(internal::kVersionActiveColumn), &versions);
    }
    return versions;
  });
}

Status SqlStore::ActivateVersion(int64_t class_id, int64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kForRows));
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t changed,
        session_->Execute(internal::kActivateVersionSql, {SqlInt(class_id), SqlInt(version)}));
    if (changed == 0) return internal::VersionNotFound(class_id, version);
    return Status::Ok();
  });
}

Status SqlStore::PruneVersions(int64_t class_id, int keep) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateKeepVersions(keep));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kForRows));
    return session_->Execute(internal::kPruneVersionsSql, {SqlInt(class_id), SqlInt(keep)})
        .status();
  });
}

// ---- stereo examples -------------------------------------------------------------------

Result<std::vector<int64_t>> SqlStore::AddStereoExamples(
    int64_t class_id, const std::vector<StereoExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateStereoExamples(examples));
  return AddToClass(class_id, [&] { return AddStereoExamplesIn(class_id, examples); });
}

Result<std::vector<int64_t>> SqlStore::AddStereoExamplesIn(
    int64_t class_id, const std::vector<StereoExample>& examples) {
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, session_->NowUnixMs(true));
  std::vector<int64_t> ids;
  for (const StereoExample& e : examples) {
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t id,
        internal::InsertReturningId(*session_, internal::kInsertStereoExampleSql,
                                    internal::StereoExampleParams(class_id, e, now)));
    ids.push_back(id);
  }
  return ids;
}

Result<std::vector<StereoSignature>> SqlStore::LoadStereoSignatures() {
  return ReadSnapshot<std::vector<StereoSignature>>([&] { return LoadStereoSignaturesIn(); });
}

Result<std::vector<StereoSignature>> SqlStore::LoadStereoSignaturesIn() {
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows,
                              session_->Query(internal::kSelectStereoExamplesSql, {}));
  std::vector<StereoSignature> out;
  for (const SqlRow& row : rows) {
    const int64_t class_id = row.Int(1);
    if (out.empty() || out.back().class_id != class_id) {
      out.push_back(StereoSignature{class_id, row.Text(2), {}});
    }
    SILHOUETTE_ASSIGN_OR_RETURN(StereoExample e, internal::DecodeStereoRow(row));
    out.back().examples.push_back(std::move(e));
  }
  return out;
}

// ---- whole classes ---------------------------------------------------------------------

Result<ClassBundle> SqlStore::ExportClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  return ReadSnapshot<ClassBundle>([&]() -> Result<ClassBundle> {
    SILHOUETTE_ASSIGN_OR_RETURN(const ClassInfo info, OneClassIn(name));
    ClassBundle bundle;
    bundle.name = info.name;
    bundle.description = info.description;
    SILHOUETTE_ASSIGN_OR_RETURN(bundle.examples, internal::SelectExamples(*session_, info.id));
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StereoSignature> stereo, LoadStereoSignaturesIn());
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassModel> models, LoadActiveModelsIn());
    internal::TakeClassParts(info.id, std::move(stereo), std::move(models), &bundle);
    return bundle;
  });
}

Result<ClassInfo> SqlStore::ImportClass(const ClassBundle& bundle) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<std::string> svm_yaml,
                              internal::PrepareImport(bundle));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(bundle.name, bundle.description));
    SILHOUETTE_RETURN_IF_ERROR(AddExamplesIn(id, bundle.examples).status());
    SILHOUETTE_RETURN_IF_ERROR(AddStereoExamplesIn(id, bundle.stereo_examples).status());
    if (bundle.model) {
      ClassModel model = *bundle.model;
      model.class_id = id;
      model.class_name = bundle.name;
      SILHOUETTE_RETURN_IF_ERROR(SaveModelIn(model, svm_yaml).status());
    }
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(*session_, ClassFilter::Id(id)));
    return Status::Ok();
  }));
  if (created.size() != 1)
    return Status::Internal("class '" + bundle.name + "' vanished on import");
  return created.front();
}

// ---- scale-out -------------------------------------------------------------------------

Result<int64_t> SqlStore::ChangeGeneration() {
  return ReadSnapshot<int64_t>([&]() -> Result<int64_t> {
    SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows,
                                session_->Query("SELECT value FROM store_generation", {}));
    if (rows.size() != 1) return Status::DataLoss("store_generation: not one row");
    return rows.front().Int(0);
  });
}

Status SqlStore::AcquireTrainingLease(int64_t class_id, const std::string& owner, int64_t ttl_ms) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("lease.owner", owner));
  if (ttl_ms <= 0) return Status::InvalidArgument("lease.ttl_ms: must be positive");
  if (ttl_ms > kMaxLeaseTtlMs) return Status::InvalidArgument("lease.ttl_ms: more than a year");
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(*session_, class_id, ClassLock::kForRows));
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t now, session_->NowUnixMs(false));
    // Takes a free or expired lease, or renews one's own, in one statement; a lease held
    // by another owner stays as it is and the statement changes nothing.
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t taken,
        session_->Execute("INSERT INTO training_leases (class_id, owner, expires_unix_ms) "
                          "VALUES (?1, ?2, ?3) ON CONFLICT (class_id) DO UPDATE SET "
                          "owner = excluded.owner, expires_unix_ms = excluded.expires_unix_ms "
                          "WHERE training_leases.owner = excluded.owner "
                          "OR training_leases.expires_unix_ms < ?4",
                          {SqlInt(class_id), SqlText(owner), SqlInt(now + ttl_ms), SqlInt(now)}));
    if (taken > 0) return Status::Ok();
    SILHOUETTE_ASSIGN_OR_RETURN(
        const SqlRows holder,
        session_->Query("SELECT owner FROM training_leases WHERE class_id = ?1",
                        {SqlInt(class_id)}));
    return Status::FailedPrecondition(
        "class id " + std::to_string(class_id) + " is being trained by " +
        (holder.empty() ? "another server" : "'" + holder.front().Text(0) + "'"));
  });
}

Status SqlStore::ReleaseTrainingLease(int64_t class_id, const std::string& owner) {
  // Not a name the store would have given a lease to: there is nothing to release.
  if (!internal::ValidateName("lease.owner", owner).ok()) return Status::Ok();
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    return session_
        ->Execute("DELETE FROM training_leases WHERE class_id = ?1 AND owner = ?2",
                  {SqlInt(class_id), SqlText(owner)})
        .status();
  });
}

}  // namespace silhouette
