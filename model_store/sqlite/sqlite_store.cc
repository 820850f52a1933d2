// SqliteStore. The schema (version 6, PRAGMA user_version = 6, application_id 'SILH'):
//
//   classes(id INTEGER PRIMARY KEY, name TEXT UNIQUE, description TEXT,
//           created_unix_ms INTEGER, active_version INTEGER  -- 0: never trained)
//   examples(id INTEGER PRIMARY KEY, class_id -> classes ON DELETE CASCADE,
//            source TEXT, created_unix_ms INTEGER)
//   example_contours(id INTEGER PRIMARY KEY, example_id -> examples ON DELETE CASCADE,
//                    view_index INTEGER, positive INTEGER (0/1), points BLOB)
//   contour_features(contour_id -> example_contours ON DELETE CASCADE,
//                    descriptor INTEGER, dims INTEGER, vector BLOB,
//                    PRIMARY KEY (contour_id, descriptor))
//   models(id INTEGER PRIMARY KEY, class_id -> classes ON DELETE CASCADE, version INTEGER,
//          descriptor INTEGER, kernel INTEGER, c REAL, gamma REAL, degree INTEGER,
//          coef0 REAL, threshold REAL, cv_auc REAL, cv_accuracy REAL, positives INTEGER,
//          negatives INTEGER, score_sign REAL, feature_mean BLOB, feature_scale BLOB,
//          svm TEXT (OpenCV ml YAML), created_unix_ms INTEGER,
//          calibration_threshold REAL, calibration_target_fp_rate REAL,
//          calibration_cv_fp_rate REAL, calibration_expected_recall REAL,
//          calibration_positives INTEGER, calibration_negatives INTEGER (the version's
//          CombinedCalibration, the same on each of its rows),
//          UNIQUE (class_id, version, descriptor))
//   eigenspaces(model_id INTEGER PRIMARY KEY -> models ON DELETE CASCADE,
//               centring INTEGER, rows INTEGER, cols INTEGER, basis BLOB (rows x cols,
//               column-major), class_mean BLOB (rows), singular_values BLOB (cols))
//   stereo_examples(id INTEGER PRIMARY KEY, class_id -> classes ON DELETE CASCADE,
//                   colours BLOB (per region R, G, B, area fraction, palette index),
//                   scale_m REAL (D, >= 0), matches INTEGER, boundary BLOB,
//                   created_unix_ms INTEGER, silhouette_scale_m REAL (>= 0);
//                   one of the two scales > 0; region_silhouette_scale_m REAL (>= 0))
//   store_generation(id INTEGER PRIMARY KEY (= 1), value INTEGER): bumped by every
//                    content write (ChangeGeneration), not by leases
//   training_leases(class_id INTEGER PRIMARY KEY -> classes ON DELETE CASCADE,
//                   owner TEXT, expires_unix_ms INTEGER)
//
// Tables are STRICT, every column NOT NULL. Enums are stored as the library's integers
// (DescriptorKind, Kernel, EigenCssSpace::Centring: never renumbered). Blobs are
// little-endian float64 (points: int32 x, y pairs), see blob_codec.h. One model version
// of a class is one `models` row per descriptor; classes.active_version names the
// version LoadActiveModels returns. Indices on every foreign key keep cascades cheap.
//
// Migrations: kMigrations[i] takes user_version i to i + 1. Open applies the missing
// steps in order inside one transaction, so a store is at one version or the next,
// never in between. Add a step for a schema change; never edit a released one.
#include "model_store/sqlite/sqlite_store.h"

#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <memory>
#include <unordered_map>
#include <utility>

#include "model_store/blob_codec.h"
#include "model_store/class_bundle.h"
#include "model_store/model_rows.h"
#include "model_store/sqlite/sqlite_statement.h"
#include "model_store/validation.h"

namespace silhouette {
namespace {

using internal::BlobLocation;
using internal::ExecConstant;
using internal::SqliteError;
using internal::Statement;

constexpr const char* kMigrations[] = {
    // 0 -> 1: the initial schema.
    R"sql(
CREATE TABLE classes (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 128),
  description TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  active_version INTEGER NOT NULL DEFAULT 0 CHECK (active_version >= 0)
) STRICT;
CREATE TABLE examples (
  id INTEGER PRIMARY KEY,
  class_id INTEGER NOT NULL REFERENCES classes (id) ON DELETE CASCADE,
  source TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX examples_by_class ON examples (class_id);
CREATE TABLE example_contours (
  id INTEGER PRIMARY KEY,
  example_id INTEGER NOT NULL REFERENCES examples (id) ON DELETE CASCADE,
  view_index INTEGER NOT NULL,
  positive INTEGER NOT NULL CHECK (positive IN (0, 1)),
  points BLOB NOT NULL
) STRICT;
CREATE INDEX example_contours_by_example ON example_contours (example_id);
CREATE TABLE contour_features (
  contour_id INTEGER NOT NULL REFERENCES example_contours (id) ON DELETE CASCADE,
  descriptor INTEGER NOT NULL,
  dims INTEGER NOT NULL CHECK (dims >= 0),
  vector BLOB NOT NULL,
  PRIMARY KEY (contour_id, descriptor)
) STRICT;
CREATE TABLE models (
  id INTEGER PRIMARY KEY,
  class_id INTEGER NOT NULL REFERENCES classes (id) ON DELETE CASCADE,
  version INTEGER NOT NULL CHECK (version >= 1),
  descriptor INTEGER NOT NULL,
  kernel INTEGER NOT NULL,
  c REAL NOT NULL,
  gamma REAL NOT NULL,
  degree INTEGER NOT NULL,
  coef0 REAL NOT NULL,
  threshold REAL NOT NULL,
  cv_auc REAL NOT NULL,
  cv_accuracy REAL NOT NULL,
  positives INTEGER NOT NULL,
  negatives INTEGER NOT NULL,
  score_sign REAL NOT NULL,
  feature_mean BLOB NOT NULL,
  feature_scale BLOB NOT NULL,
  svm TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  UNIQUE (class_id, version, descriptor)
) STRICT;
CREATE TABLE eigenspaces (
  model_id INTEGER PRIMARY KEY REFERENCES models (id) ON DELETE CASCADE,
  centring INTEGER NOT NULL,
  rows INTEGER NOT NULL,
  cols INTEGER NOT NULL,
  basis BLOB NOT NULL,
  class_mean BLOB NOT NULL,
  singular_values BLOB NOT NULL
) STRICT;
PRAGMA application_id = 1397312584;
)sql",
    // 1 -> 2: stereo examples (Byeon 2010), beside the range examples of a class.
    R"sql(
CREATE TABLE stereo_examples (
  id INTEGER PRIMARY KEY,
  class_id INTEGER NOT NULL REFERENCES classes (id) ON DELETE CASCADE,
  colours BLOB NOT NULL,
  scale_m REAL NOT NULL CHECK (scale_m > 0),
  matches INTEGER NOT NULL CHECK (matches >= 0),
  boundary BLOB NOT NULL,
  created_unix_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX stereo_examples_by_class ON stereo_examples (class_id);
)sql",
    // 2 -> 3: the silhouette scale beside D; D may be 0 (a smooth object's pair without
    // curve-feature matches) as long as one of the two scales is set. SQLite cannot
    // change a CHECK in place: the table is rebuilt, rows and ids kept, old rows with
    // silhouette_scale_m 0 (the recogniser falls back to D for them).
    R"sql(
CREATE TABLE stereo_examples_v3 (
  id INTEGER PRIMARY KEY,
  class_id INTEGER NOT NULL REFERENCES classes (id) ON DELETE CASCADE,
  colours BLOB NOT NULL,
  scale_m REAL NOT NULL CHECK (scale_m >= 0),
  matches INTEGER NOT NULL CHECK (matches >= 0),
  boundary BLOB NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  silhouette_scale_m REAL NOT NULL DEFAULT 0 CHECK (silhouette_scale_m >= 0),
  CHECK (scale_m > 0 OR silhouette_scale_m > 0)
) STRICT;
INSERT INTO stereo_examples_v3 (id, class_id, colours, scale_m, matches, boundary, created_unix_ms)
  SELECT id, class_id, colours, scale_m, matches, boundary, created_unix_ms FROM stereo_examples;
DROP TABLE stereo_examples;
ALTER TABLE stereo_examples_v3 RENAME TO stereo_examples;
CREATE INDEX stereo_examples_by_class ON stereo_examples (class_id);
)sql",
    // 3 -> 4 (scale-out): a change counter that every content write bumps, so
    // servers sharing the file can poll for changes, and training leases, so two of
    // them never train one class at once.
    R"sql(
CREATE TABLE store_generation (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  value INTEGER NOT NULL
) STRICT;
INSERT INTO store_generation (id, value) VALUES (1, 0);
CREATE TABLE training_leases (
  class_id INTEGER PRIMARY KEY REFERENCES classes (id) ON DELETE CASCADE,
  owner TEXT NOT NULL,
  expires_unix_ms INTEGER NOT NULL
) STRICT;
)sql",
    // 4 -> 5: the threshold of the combined vote, calibrated for a false-positive rate
    // on held-out negatives, with what it promises; the same on every row of a version.
    // Older versions keep the paper's margin 0 (all zero: uncalibrated).
    R"sql(
ALTER TABLE models ADD COLUMN calibration_threshold REAL NOT NULL DEFAULT 0;
ALTER TABLE models ADD COLUMN calibration_target_fp_rate REAL NOT NULL DEFAULT 0;
ALTER TABLE models ADD COLUMN calibration_cv_fp_rate REAL NOT NULL DEFAULT 0;
ALTER TABLE models ADD COLUMN calibration_expected_recall REAL NOT NULL DEFAULT 0;
ALTER TABLE models ADD COLUMN calibration_positives INTEGER NOT NULL DEFAULT 0;
ALTER TABLE models ADD COLUMN calibration_negatives INTEGER NOT NULL DEFAULT 0;
)sql",
    // 5 -> 6: the silhouette scale of the region of a stereo example's colours within its
    // mark (StereoExample::region_silhouette_scale_m); older rows 0 (not measured).
    R"sql(
ALTER TABLE stereo_examples ADD COLUMN region_silhouette_scale_m REAL NOT NULL DEFAULT 0
  CHECK (region_silhouette_scale_m >= 0);
)sql",
};
constexpr int kNumMigrations = static_cast<int>(std::size(kMigrations));
// "SILH": marks the file as ours, so another application's database is refused.
constexpr int64_t kApplicationId = 1397312584;

int64_t NowUnixMs() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

Result<int64_t> QueryInt(sqlite3* db, const char* sql) {
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st, Statement::Prepare(db, sql));
  SILHOUETTE_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return Status::Internal(std::string("no result from '") + sql + "'");
  return st.ColumnInt(0);
}

// Reads the header before anything writes, so a foreign or newer file stays untouched.
// `version` gets the store's schema version.
Status CheckHeader(sqlite3* db, int64_t* version) {
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t app, QueryInt(db, "PRAGMA application_id"));
  SILHOUETTE_ASSIGN_OR_RETURN(*version, QueryInt(db, "PRAGMA user_version"));
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t objects,
                              QueryInt(db, "SELECT count(*) FROM sqlite_schema"));
  if (app != 0 && app != kApplicationId) {
    return Status::FailedPrecondition("application_id " + std::to_string(app) +
                                      " is another program's; not a silhouette store");
  }
  if (app == 0 && (*version != 0 || objects != 0)) {
    return Status::FailedPrecondition("a database that is neither empty nor a silhouette store");
  }
  if (*version < 0) return Status::DataLoss("negative schema version " + std::to_string(*version));
  if (*version > kNumMigrations) {
    return Status::FailedPrecondition(
        "schema version " + std::to_string(*version) + " is newer than this program's " +
        std::to_string(kNumMigrations) + "; left untouched (run a newer silhouette)");
  }
  return Status::Ok();
}

enum class ClassFilter { kAll, kById, kByName };

// Counts come from SQL aggregates, so they are consistent with the rows they count.
Result<std::vector<ClassInfo>> QueryClasses(sqlite3* db, ClassFilter filter, int64_t id,
                                            const std::string& name) {
  static const std::string kSelect = R"sql(
SELECT c.id, c.name, c.description, c.created_unix_ms, c.active_version,
  (SELECT AVG(m.cv_auc) FROM models m WHERE m.class_id = c.id AND m.version = c.active_version),
  (SELECT MAX(m.calibration_target_fp_rate) FROM models m
     WHERE m.class_id = c.id AND m.version = c.active_version),
  (SELECT MAX(m.calibration_expected_recall) FROM models m
     WHERE m.class_id = c.id AND m.version = c.active_version),
  (SELECT COUNT(*) FROM examples e WHERE e.class_id = c.id),
  (SELECT COUNT(*) FROM example_contours ec JOIN examples e ON ec.example_id = e.id
     WHERE e.class_id = c.id AND ec.positive = 1),
  (SELECT COUNT(*) FROM example_contours ec JOIN examples e ON ec.example_id = e.id
     WHERE e.class_id = c.id AND ec.positive = 0),
  (SELECT COUNT(*) FROM stereo_examples s WHERE s.class_id = c.id)
FROM classes c)sql";
  static const std::string kAll = kSelect + " ORDER BY c.name";
  static const std::string kById = kSelect + " WHERE c.id = ?1";
  static const std::string kByName = kSelect + " WHERE c.name = ?1";
  const std::string& sql = filter == ClassFilter::kAll    ? kAll
                           : filter == ClassFilter::kById ? kById
                                                          : kByName;
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st, Statement::Prepare(db, sql.c_str()));
  if (filter == ClassFilter::kById) SILHOUETTE_RETURN_IF_ERROR(st.BindInt(1, id));
  if (filter == ClassFilter::kByName) SILHOUETTE_RETURN_IF_ERROR(st.BindText(1, name));
  std::vector<ClassInfo> out;
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    ClassInfo info;
    info.id = st.ColumnInt(0);
    info.name = st.ColumnText(1);
    info.description = st.ColumnText(2);
    info.created_unix_ms = st.ColumnInt(3);
    info.active_version = st.ColumnInt(4);
    info.active_cv_auc = st.ColumnDouble(5);  // NULL (untrained) reads as 0
    info.active_target_fp_rate = st.ColumnDouble(6);
    info.active_expected_recall = st.ColumnDouble(7);
    info.num_examples = static_cast<int>(st.ColumnInt(8));
    info.num_positive_contours = static_cast<int>(st.ColumnInt(9));
    info.num_negative_contours = static_cast<int>(st.ColumnInt(10));
    info.num_stereo_examples = static_cast<int>(st.ColumnInt(11));
    out.push_back(std::move(info));
  }
  return out;
}

Status ClassMustExist(sqlite3* db, int64_t class_id) {
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st,
                              Statement::Prepare(db, "SELECT 1 FROM classes WHERE id = ?1"));
  SILHOUETTE_RETURN_IF_ERROR(st.BindInt(1, class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return Status::NotFound("class id " + std::to_string(class_id) + ": not found");
  return Status::Ok();
}

}  // namespace

const int SqliteStore::kSchemaVersion = kNumMigrations;

Status SqliteStore::Params::Validate() const {
  if (busy_timeout_ms < 0) return Status::InvalidArgument("busy_timeout_ms: negative");
  return Status::Ok();
}

Result<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path,
                                                       const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (path.empty()) return Status::InvalidArgument("model store path: empty");
  const std::string where = "model store '" + path + "'";
  sqlite3* db = nullptr;
  // NOMUTEX: the store's own mutex serialises every use of the connection.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Status status = Status::InvalidArgument(
        where + ": cannot open: " + (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
    sqlite3_close_v2(db);
    return status;
  }
  std::unique_ptr<SqliteStore> store(new SqliteStore(db, path));
  Status status = store->Setup(params);
  if (!status.ok()) return status.WithPrefix(where);
  return Result<std::unique_ptr<SqliteStore>>(std::move(store));
}

Result<std::unique_ptr<ModelStore>> OpenSqliteStore(const std::string& path) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::unique_ptr<SqliteStore> store, SqliteStore::Open(path));
  return Result<std::unique_ptr<ModelStore>>(std::move(store));
}

SqliteStore::SqliteStore(sqlite3* db, std::string path) : path_(std::move(path)), db_(db) {}

SqliteStore::~SqliteStore() { sqlite3_close_v2(db_); }

Status SqliteStore::Setup(const Params& params) {
  std::lock_guard<std::mutex> lock(mu_);
  // Connection settings first: none of them writes to the file.
  sqlite3_extended_result_codes(db_, 1);
  const int rc = sqlite3_busy_timeout(db_, params.busy_timeout_ms);
  if (rc != SQLITE_OK) return SqliteError(db_, rc, "busy_timeout");
  SILHOUETTE_RETURN_IF_ERROR(ExecConstant(db_, "PRAGMA foreign_keys = ON"));
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t foreign_keys, QueryInt(db_, "PRAGMA foreign_keys"));
  if (foreign_keys != 1) {
    return Status::FailedPrecondition("this SQLite has no foreign keys (cascades need them)");
  }
  int64_t version = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckHeader(db_, &version));
  if (path_ != ":memory:") {
    // WAL: readers keep their snapshot while one writer appends, across processes too.
    // The mode is kept in the file, so this is a no-op after the first open.
    SILHOUETTE_ASSIGN_OR_RETURN(Statement wal,
                                Statement::Prepare(db_, "PRAGMA journal_mode = WAL"));
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, wal.Step());
    const std::string mode = row ? wal.ColumnText(0) : "";
    if (mode != "wal") {
      return Status::FailedPrecondition("cannot use WAL journal mode (got '" + mode + "')");
    }
  }
  // synchronous stays FULL (SQLite's default): writes are rare and a trained model must
  // survive a power cut once SaveModel has returned.
  if (version == kNumMigrations) return Status::Ok();
  return Migrate();
}

Status SqliteStore::Migrate() {
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    // Again under the write lock: another process may have migrated meanwhile.
    int64_t version = 0;
    SILHOUETTE_RETURN_IF_ERROR(CheckHeader(db_, &version));
    for (int64_t v = version; v < kNumMigrations; ++v) {
      const std::string step = "migration to schema version " + std::to_string(v + 1);
      SILHOUETTE_RETURN_IF_ERROR(ExecConstant(db_, kMigrations[v]).WithPrefix(step));
      // PRAGMA takes no bound parameters; the number is ours, never user data.
      const std::string set_version = "PRAGMA user_version = " + std::to_string(v + 1);
      SILHOUETTE_RETURN_IF_ERROR(ExecConstant(db_, set_version.c_str()).WithPrefix(step));
    }
    return Status::Ok();
  });
}

Status SqliteStore::InTransaction(Transaction kind, const std::function<Status()>& body) {
  SILHOUETTE_RETURN_IF_ERROR(
      ExecConstant(db_, kind == Transaction::kRead ? "BEGIN" : "BEGIN IMMEDIATE"));
  Status status = body();
  if (status.ok() && kind == Transaction::kWrite) {
    status = ExecConstant(db_, "UPDATE store_generation SET value = value + 1");
  }
  if (status.ok()) status = ExecConstant(db_, "COMMIT");
  // After some failures SQLite has already rolled back; only roll back what is still
  // open. ROLLBACK's own error would hide the one that matters.
  if (!status.ok() && !sqlite3_get_autocommit(db_)) (void)ExecConstant(db_, "ROLLBACK");
  return status;
}

Result<ClassInfo> SqliteStore::CreateClass(const std::string& name,
                                           const std::string& description) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateDescription(description));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(name, description));
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(db_, ClassFilter::kById, id, ""));
    return Status::Ok();
  }));
  if (created.size() != 1) return Status::Internal("class '" + name + "' vanished on creation");
  return created.front();
}

Result<int64_t> SqliteStore::CreateClassIn(const std::string& name,
                                           const std::string& description) {
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db_,
                         "INSERT INTO classes (name, description, created_unix_ms, "
                         "active_version) VALUES (?1, ?2, ?3, 0)"));
  SILHOUETTE_RETURN_IF_ERROR(insert.BindText(1, name));
  SILHOUETTE_RETURN_IF_ERROR(insert.BindText(2, description));
  SILHOUETTE_RETURN_IF_ERROR(insert.BindInt(3, NowUnixMs()));
  // The UNIQUE constraint decides, so two processes cannot both create the name.
  const Status run = insert.Run();
  if (run.code() == StatusCode::kAlreadyExists) {
    return Status::AlreadyExists("class.name: '" + name + "' already exists");
  }
  SILHOUETTE_RETURN_IF_ERROR(run);
  return sqlite3_last_insert_rowid(db_);
}

Result<std::vector<ClassInfo>> SqliteStore::ListClasses() {
  std::lock_guard<std::mutex> lock(mu_);
  return QueryClasses(db_, ClassFilter::kAll, 0, "");
}

Result<ClassInfo> SqliteStore::GetClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassInfo> found,
                              QueryClasses(db_, ClassFilter::kByName, 0, name));
  if (found.empty()) return Status::NotFound("class '" + name + "': not found");
  return found.front();
}

Status SqliteStore::DeleteClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(Statement del,
                                Statement::Prepare(db_, "DELETE FROM classes WHERE name = ?1"));
    SILHOUETTE_RETURN_IF_ERROR(del.BindText(1, name));
    SILHOUETTE_RETURN_IF_ERROR(del.Run());
    // Counts the class row only; its examples and models go by ON DELETE CASCADE.
    if (sqlite3_changes(db_) == 0) return Status::NotFound("class '" + name + "': not found");
    return Status::Ok();
  });
}

Result<std::vector<int64_t>> SqliteStore::AddExamples(int64_t class_id,
                                                      const std::vector<NewExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateExamples(examples));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<int64_t> ids;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(
      Transaction::kWrite, [&]() -> Status { return AddExamplesIn(class_id, examples, &ids); }));
  return ids;
}

Status SqliteStore::AddExamplesIn(int64_t class_id, const std::vector<NewExample>& examples,
                                  std::vector<int64_t>* ids) {
  ids->clear();
  SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement add_example,
      Statement::Prepare(db_,
                         "INSERT INTO examples (class_id, source, created_unix_ms) "
                         "VALUES (?1, ?2, ?3)"));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement add_contour,
      Statement::Prepare(db_,
                         "INSERT INTO example_contours (example_id, view_index, positive, "
                         "points) VALUES (?1, ?2, ?3, ?4)"));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement add_feature,
      Statement::Prepare(db_,
                         "INSERT INTO contour_features (contour_id, descriptor, dims, vector) "
                         "VALUES (?1, ?2, ?3, ?4)"));
  const int64_t now = NowUnixMs();
  for (const NewExample& example : examples) {
    SILHOUETTE_RETURN_IF_ERROR(add_example.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(add_example.BindText(2, example.source));
    SILHOUETTE_RETURN_IF_ERROR(add_example.BindInt(3, now));
    SILHOUETTE_RETURN_IF_ERROR(add_example.Run());
    const int64_t example_id = sqlite3_last_insert_rowid(db_);
    ids->push_back(example_id);
    for (const StoredContour& contour : example.contours) {
      SILHOUETTE_RETURN_IF_ERROR(add_contour.BindInt(1, example_id));
      SILHOUETTE_RETURN_IF_ERROR(add_contour.BindInt(2, contour.view_index));
      SILHOUETTE_RETURN_IF_ERROR(add_contour.BindInt(3, contour.positive ? 1 : 0));
      SILHOUETTE_RETURN_IF_ERROR(add_contour.BindBlob(4, internal::EncodePoints(contour.points)));
      SILHOUETTE_RETURN_IF_ERROR(add_contour.Run());
      const int64_t contour_id = sqlite3_last_insert_rowid(db_);
      for (const auto& [kind, vector] : contour.features) {
        SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(1, contour_id));
        SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(2, static_cast<int64_t>(kind)));
        SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(3, vector.size()));
        SILHOUETTE_RETURN_IF_ERROR(add_feature.BindBlob(4, internal::EncodeVector(vector)));
        SILHOUETTE_RETURN_IF_ERROR(add_feature.Run());
      }
    }
  }
  return Status::Ok();
}

Result<std::vector<StoredContour>> SqliteStore::LoadContours(int64_t class_id) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<StoredContour> contours;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(contours, LoadContoursIn(class_id));
    return Status::Ok();
  }));
  return contours;
}

Result<std::vector<StoredContour>> SqliteStore::LoadContoursIn(int64_t class_id) {
  std::vector<StoredContour> contours;
  SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement select_contours,
      Statement::Prepare(db_,
                         "SELECT ec.id, ec.view_index, ec.positive, ec.points, "
                         "ec.example_id "
                         "FROM example_contours ec JOIN examples e ON ec.example_id = e.id "
                         "WHERE e.class_id = ?1 ORDER BY ec.id"));
  SILHOUETTE_RETURN_IF_ERROR(select_contours.BindInt(1, class_id));
  std::unordered_map<int64_t, size_t> index_of;
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select_contours.Step());
    if (!row) break;
    const int64_t id = select_contours.ColumnInt(0);
    const int64_t view = select_contours.ColumnInt(1);
    const BlobLocation where{"example_contours", std::to_string(id), "points"};
    if (view < 0 || view > std::numeric_limits<int>::max()) {
      return Status::DataLoss("example_contours row " + std::to_string(id) +
                              " column view_index: out of range");
    }
    StoredContour contour;
    contour.id = id;
    contour.view_index = static_cast<int>(view);
    contour.positive = select_contours.ColumnInt(2) != 0;
    contour.example_id = select_contours.ColumnInt(4);
    SILHOUETTE_ASSIGN_OR_RETURN(contour.points,
                                internal::DecodePoints(select_contours.ColumnBlob(3), where));
    index_of[id] = contours.size();
    contours.push_back(std::move(contour));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement select_features,
      Statement::Prepare(db_,
                         "SELECT cf.contour_id, cf.descriptor, cf.dims, cf.vector "
                         "FROM contour_features cf "
                         "JOIN example_contours ec ON cf.contour_id = ec.id "
                         "JOIN examples e ON ec.example_id = e.id "
                         "WHERE e.class_id = ?1 ORDER BY cf.contour_id, cf.descriptor"));
  SILHOUETTE_RETURN_IF_ERROR(select_features.BindInt(1, class_id));
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select_features.Step());
    if (!row) break;
    const int64_t contour_id = select_features.ColumnInt(0);
    const int64_t descriptor = select_features.ColumnInt(1);
    const int64_t dims = select_features.ColumnInt(2);
    const std::string key = "(contour " + std::to_string(contour_id) + ", descriptor " +
                            std::to_string(descriptor) + ")";
    if (!internal::KnownDescriptor(descriptor)) {
      return Status::DataLoss("contour_features row " + key + " column descriptor: unknown");
    }
    if (dims < 0) return Status::DataLoss("contour_features row " + key + " column dims: negative");
    const auto at = index_of.find(contour_id);
    if (at == index_of.end()) continue;  // not reachable: the join picked the same contours
    SILHOUETTE_ASSIGN_OR_RETURN(
        FeatureVector vector,
        internal::DecodeVector(select_features.ColumnBlob(3), dims,
                               BlobLocation{"contour_features", key, "vector"}));
    contours[at->second].features[static_cast<DescriptorKind>(descriptor)] = std::move(vector);
  }
  return contours;
}

Status SqliteStore::AddFeatures(const std::vector<ContourFeature>& features) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateContourFeatures(features));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement contour_exists,
        Statement::Prepare(db_, "SELECT 1 FROM example_contours WHERE id = ?1"));
    // DO NOTHING: a vector stored earlier (from the original scan) stays authoritative.
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement add_feature,
        Statement::Prepare(db_,
                           "INSERT INTO contour_features (contour_id, descriptor, dims, vector) "
                           "VALUES (?1, ?2, ?3, ?4) ON CONFLICT DO NOTHING"));
    for (size_t i = 0; i < features.size(); ++i) {
      const ContourFeature& f = features[i];
      SILHOUETTE_RETURN_IF_ERROR(contour_exists.BindInt(1, f.contour_id));
      SILHOUETTE_ASSIGN_OR_RETURN(const bool found, contour_exists.Step());
      contour_exists.Reset();
      if (!found) {
        return Status::NotFound("features[" + std::to_string(i) + "].contour_id: no contour " +
                                std::to_string(f.contour_id));
      }
      SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(1, f.contour_id));
      SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(2, static_cast<int64_t>(f.kind)));
      SILHOUETTE_RETURN_IF_ERROR(add_feature.BindInt(3, f.vector.size()));
      SILHOUETTE_RETURN_IF_ERROR(add_feature.BindBlob(4, internal::EncodeVector(f.vector)));
      SILHOUETTE_RETURN_IF_ERROR(add_feature.Run());
    }
    return Status::Ok();
  });
}

Result<int64_t> SqliteStore::SaveModel(const ClassModel& model) {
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

Result<int64_t> SqliteStore::SaveModelIn(const ClassModel& model,
                                         const std::vector<std::string>& svm_yaml) {
  const std::string class_key = "class id " + std::to_string(model.class_id);
  SILHOUETTE_ASSIGN_OR_RETURN(Statement select_class,
                              Statement::Prepare(db_, "SELECT name FROM classes WHERE id = ?1"));
  SILHOUETTE_RETURN_IF_ERROR(select_class.BindInt(1, model.class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(const bool found, select_class.Step());
  if (!found) return Status::NotFound(class_key + ": not found");
  const std::string name = select_class.ColumnText(0);
  if (!model.class_name.empty() && model.class_name != name) {
    return Status::InvalidArgument("model.class_name: '" + model.class_name +
                                   "' is not the name of " + class_key + " ('" + name + "')");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement next_version,
      Statement::Prepare(db_,
                         "SELECT COALESCE(MAX(version), 0) + 1 FROM models WHERE class_id = ?1"));
  SILHOUETTE_RETURN_IF_ERROR(next_version.BindInt(1, model.class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(const bool row, next_version.Step());
  if (!row) return Status::Internal("no next version for " + class_key);
  const int64_t version = next_version.ColumnInt(0);

  SILHOUETTE_ASSIGN_OR_RETURN(Statement insert_model,
                              Statement::Prepare(db_, internal::kInsertModelSql));
  SILHOUETTE_ASSIGN_OR_RETURN(Statement insert_space,
                              Statement::Prepare(db_, internal::kInsertEigenspaceSql));
  const int64_t now = NowUnixMs();
  for (size_t i = 0; i < model.descriptors.size(); ++i) {
    const DescriptorModel& d = model.descriptors[i];
    SILHOUETTE_RETURN_IF_ERROR(internal::BindModel(model.class_id, version, d, model.calibration,
                                                   svm_yaml[i], now, &insert_model));
    SILHOUETTE_RETURN_IF_ERROR(insert_model.Run());
    if (!d.eigenspace) continue;
    SILHOUETTE_RETURN_IF_ERROR(
        internal::BindEigenspace(sqlite3_last_insert_rowid(db_), *d.eigenspace, &insert_space));
    SILHOUETTE_RETURN_IF_ERROR(insert_space.Run());
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement activate,
      Statement::Prepare(db_, "UPDATE classes SET active_version = ?1 WHERE id = ?2"));
  SILHOUETTE_RETURN_IF_ERROR(activate.BindInt(1, version));
  SILHOUETTE_RETURN_IF_ERROR(activate.BindInt(2, model.class_id));
  SILHOUETTE_RETURN_IF_ERROR(activate.Run());
  return version;
}

Result<std::vector<ClassModel>> SqliteStore::LoadActiveModels() {
  std::lock_guard<std::mutex> lock(mu_);
  return LoadActiveModelsIn();
}

Result<std::vector<ClassModel>> SqliteStore::LoadActiveModelsIn() {
  // One statement, so one consistent snapshot without an explicit transaction.
  SILHOUETTE_ASSIGN_OR_RETURN(Statement select,
                              Statement::Prepare(db_, internal::kSelectActiveModelsSql));
  std::vector<ClassModel> models;
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select.Step());
    if (!row) break;
    SILHOUETTE_ASSIGN_OR_RETURN(const internal::ActiveModelRow head,
                                internal::ReadActiveModelRow(select));
    SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel descriptor, internal::DecodeModelRow(select));
    internal::AppendModelRow(head, std::move(descriptor), &models);
  }
  return models;
}

Result<std::vector<ModelVersion>> SqliteStore::ListVersions(int64_t class_id) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ModelVersion> versions;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
    SILHOUETTE_ASSIGN_OR_RETURN(Statement select,
                                Statement::Prepare(db_, internal::kSelectVersionsSql));
    SILHOUETTE_RETURN_IF_ERROR(select.BindInt(1, class_id));
    while (true) {
      SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select.Step());
      if (!row) break;
      SILHOUETTE_ASSIGN_OR_RETURN(const internal::ActiveModelRow head,
                                  internal::ReadActiveModelRow(select));
      SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel descriptor, internal::DecodeModelRow(select));
      internal::AppendVersionRow(head, std::move(descriptor),
                                 select.ColumnInt(internal::kVersionCreatedColumn),
                                 select.ColumnInt(internal::kVersionActiveColumn), &versions);
    }
    return Status::Ok();
  }));
  return versions;
}

Status SqliteStore::ActivateVersion(int64_t class_id, int64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
    SILHOUETTE_ASSIGN_OR_RETURN(Statement activate,
                                Statement::Prepare(db_, internal::kActivateVersionSql));
    SILHOUETTE_RETURN_IF_ERROR(activate.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(activate.BindInt(2, version));
    SILHOUETTE_RETURN_IF_ERROR(activate.Run());
    if (sqlite3_changes(db_) == 0) return internal::VersionNotFound(class_id, version);
    return Status::Ok();
  });
}

Status SqliteStore::PruneVersions(int64_t class_id, int keep) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateKeepVersions(keep));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
    SILHOUETTE_ASSIGN_OR_RETURN(Statement prune,
                                Statement::Prepare(db_, internal::kPruneVersionsSql));
    SILHOUETTE_RETURN_IF_ERROR(prune.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(prune.BindInt(2, keep));
    return prune.Run();
  });
}

Result<ClassBundle> SqliteStore::ExportClass(const std::string& name) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("class.name", name));
  std::lock_guard<std::mutex> lock(mu_);
  ClassBundle bundle;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    bundle = ClassBundle{};
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassInfo> found,
                                QueryClasses(db_, ClassFilter::kByName, 0, name));
    if (found.empty()) return Status::NotFound("class '" + name + "': not found");
    const ClassInfo& info = found.front();
    bundle.name = info.name;
    bundle.description = info.description;
    // Examples oldest first, each with its contours in stored order.
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement sources,
        Statement::Prepare(db_, "SELECT id, source FROM examples WHERE class_id = ?1 ORDER BY id"));
    SILHOUETTE_RETURN_IF_ERROR(sources.BindInt(1, info.id));
    std::unordered_map<int64_t, size_t> example_at;
    while (true) {
      SILHOUETTE_ASSIGN_OR_RETURN(const bool row, sources.Step());
      if (!row) break;
      example_at[sources.ColumnInt(0)] = bundle.examples.size();
      bundle.examples.push_back(NewExample{.source = sources.ColumnText(1), .contours = {}});
    }
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StoredContour> contours, LoadContoursIn(info.id));
    for (StoredContour& c : contours) {
      const auto at = example_at.find(c.example_id);
      if (at == example_at.end()) continue;  // not reachable: same snapshot, same class
      bundle.examples[at->second].contours.push_back(std::move(c));
    }
    // An example whose contours all went (never written so) would not import.
    std::erase_if(bundle.examples, [](const NewExample& e) { return e.contours.empty(); });
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StereoSignature> stereo, LoadStereoSignaturesIn());
    SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ClassModel> models, LoadActiveModelsIn());
    internal::TakeClassParts(info.id, std::move(stereo), std::move(models), &bundle);
    return Status::Ok();
  }));
  return bundle;
}

Result<ClassInfo> SqliteStore::ImportClass(const ClassBundle& bundle) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<std::string> svm_yaml,
                              internal::PrepareImport(bundle));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ClassInfo> created;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(const int64_t id, CreateClassIn(bundle.name, bundle.description));
    std::vector<int64_t> ids;
    if (!bundle.examples.empty()) {
      SILHOUETTE_RETURN_IF_ERROR(AddExamplesIn(id, bundle.examples, &ids));
    }
    if (!bundle.stereo_examples.empty()) {
      SILHOUETTE_RETURN_IF_ERROR(AddStereoExamplesIn(id, bundle.stereo_examples, &ids));
    }
    if (bundle.model) {
      ClassModel model = *bundle.model;
      model.class_id = id;
      model.class_name = bundle.name;
      SILHOUETTE_RETURN_IF_ERROR(SaveModelIn(model, svm_yaml).status());
    }
    SILHOUETTE_ASSIGN_OR_RETURN(created, QueryClasses(db_, ClassFilter::kById, id, ""));
    return Status::Ok();
  }));
  if (created.size() != 1)
    return Status::Internal("class '" + bundle.name + "' vanished on import");
  return created.front();
}

namespace {

// Problems PRAGMA integrity_check and foreign_key_check report on `db` (at most 5,
// "; "-separated), and their count.
Result<std::pair<int, std::string>> IntegrityProblems(sqlite3* db) {
  std::string problems;
  int count = 0;
  const auto note = [&](const std::string& what) {
    if (++count <= 5) problems += (problems.empty() ? "" : "; ") + what;
  };
  {
    SILHOUETTE_ASSIGN_OR_RETURN(Statement check, Statement::Prepare(db, "PRAGMA integrity_check"));
    while (true) {
      SILHOUETTE_ASSIGN_OR_RETURN(const bool row, check.Step());
      if (!row) break;
      const std::string line = check.ColumnText(0);
      if (line != "ok") note(line);
    }
  }
  SILHOUETTE_ASSIGN_OR_RETURN(Statement fk, Statement::Prepare(db, "PRAGMA foreign_key_check"));
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, fk.Step());
    if (!row) break;
    note(fk.ColumnText(0) + " row " + fk.ColumnText(1) + " references a missing " +
         fk.ColumnText(2) + " row");
  }
  return std::make_pair(count, problems);
}

// Copies every page of `from` into `to` in one step (sqlite3_backup).
Status CopyDatabase(sqlite3* from, sqlite3* to, const std::string& what) {
  sqlite3_backup* backup = sqlite3_backup_init(to, "main", from, "main");
  if (backup == nullptr) return SqliteError(to, sqlite3_errcode(to), what);
  const int step = sqlite3_backup_step(backup, -1);
  const int finish = sqlite3_backup_finish(backup);
  if (step != SQLITE_DONE) return SqliteError(to, step, what);
  if (finish != SQLITE_OK) return SqliteError(to, finish, what);
  return Status::Ok();
}

}  // namespace

Status SqliteStore::BackupTo(const std::string& path) {
  if (path.empty() || path == ":memory:") {
    return Status::InvalidArgument("backup path: must name a new file");
  }
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    return Status::InvalidArgument("backup path '" + path + "': exists (not overwritten)");
  }
  sqlite3* dest = nullptr;
  if (sqlite3_open_v2(path.c_str(), &dest, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = dest != nullptr ? sqlite3_errmsg(dest) : "out of memory";
    sqlite3_close_v2(dest);
    std::filesystem::remove(path, ec);
    return Status::InvalidArgument("backup path '" + path + "': cannot create: " + why);
  }
  Status copied;
  {
    std::lock_guard<std::mutex> lock(mu_);
    copied = CopyDatabase(db_, dest, "backup to '" + path + "'");
  }
  sqlite3_close_v2(dest);
  if (!copied.ok()) {
    std::filesystem::remove(path, ec);
    return Status::InvalidArgument(copied.message());
  }
  return Status::Ok();
}

Status SqliteStore::RestoreFrom(const std::string& path) {
  const std::string where = "restore from '" + path + "'";
  sqlite3* src = nullptr;
  if (sqlite3_open_v2(path.c_str(), &src, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = src != nullptr ? sqlite3_errmsg(src) : "out of memory";
    sqlite3_close_v2(src);
    return Status::InvalidArgument(where + ": cannot open: " + why);
  }
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> closer(src, sqlite3_close_v2);
  int64_t version = 0;
  Status header = CheckHeader(src, &version);
  if (!header.ok()) return Status::InvalidArgument(where + ": " + header.message());
  if (version == 0) return Status::InvalidArgument(where + ": an empty database, not a store");
  Result<std::pair<int, std::string>> problems = IntegrityProblems(src);
  if (!problems.ok()) return Status::InvalidArgument(where + ": " + problems.status().message());
  if (problems->first > 0) {
    return Status::InvalidArgument(where + ": " + std::to_string(problems->first) +
                                   " problem(s): " + problems->second);
  }
  std::lock_guard<std::mutex> lock(mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t generation,
                              QueryInt(db_, "SELECT value FROM store_generation"));
  Status copied = CopyDatabase(src, db_, where);
  if (!copied.ok()) return Status::InvalidArgument(copied.message());
  if (version < kNumMigrations) SILHOUETTE_RETURN_IF_ERROR(Migrate());
  // The backup's counter may be behind this store's: move past both, so that servers
  // polling ChangeGeneration see the restore as a change.
  return InTransaction(Transaction::kLease, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement bump,
        Statement::Prepare(db_, "UPDATE store_generation SET value = max(value, ?1) + 1"));
    SILHOUETTE_RETURN_IF_ERROR(bump.BindInt(1, generation));
    return bump.Run();
  });
}

Result<int64_t> SqliteStore::ChangeGeneration() {
  std::lock_guard<std::mutex> lock(mu_);
  return QueryInt(db_, "SELECT value FROM store_generation");
}

Status SqliteStore::AcquireTrainingLease(int64_t class_id, const std::string& owner,
                                         int64_t ttl_ms) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateName("lease.owner", owner));
  if (ttl_ms <= 0) return Status::InvalidArgument("lease.ttl_ms: must be positive");
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
    const int64_t now = NowUnixMs();
    // Takes a free or expired lease, or renews one's own, in one statement; a lease held
    // by another owner stays as it is and the statement changes nothing.
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement take,
        Statement::Prepare(db_,
                           "INSERT INTO training_leases (class_id, owner, expires_unix_ms) "
                           "VALUES (?1, ?2, ?3) ON CONFLICT (class_id) DO UPDATE SET "
                           "owner = excluded.owner, expires_unix_ms = excluded.expires_unix_ms "
                           "WHERE training_leases.owner = excluded.owner "
                           "OR training_leases.expires_unix_ms < ?4"));
    SILHOUETTE_RETURN_IF_ERROR(take.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(take.BindText(2, owner));
    SILHOUETTE_RETURN_IF_ERROR(take.BindInt(3, now + ttl_ms));
    SILHOUETTE_RETURN_IF_ERROR(take.BindInt(4, now));
    SILHOUETTE_RETURN_IF_ERROR(take.Run());
    if (sqlite3_changes(db_) > 0) return Status::Ok();
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement holder,
        Statement::Prepare(db_, "SELECT owner FROM training_leases WHERE class_id = ?1"));
    SILHOUETTE_RETURN_IF_ERROR(holder.BindInt(1, class_id));
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, holder.Step());
    return Status::FailedPrecondition("class id " + std::to_string(class_id) +
                                      " is being trained by " +
                                      (row ? "'" + holder.ColumnText(0) + "'" : "another server"));
  });
}

Status SqliteStore::ReleaseTrainingLease(int64_t class_id, const std::string& owner) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(Transaction::kLease, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(
        Statement release,
        Statement::Prepare(db_, "DELETE FROM training_leases WHERE class_id = ?1 AND owner = ?2"));
    SILHOUETTE_RETURN_IF_ERROR(release.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(release.BindText(2, owner));
    return release.Run();
  });
}

Status SqliteStore::CheckIntegrity() {
  std::lock_guard<std::mutex> lock(mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(const auto problems, IntegrityProblems(db_));
  if (problems.first == 0) return Status::Ok();
  return Status::DataLoss("model store '" + path_ + "': " + std::to_string(problems.first) +
                          " problem(s): " + problems.second);
}

Result<std::vector<int64_t>> SqliteStore::AddStereoExamples(
    int64_t class_id, const std::vector<StereoExample>& examples) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateStereoExamples(examples));
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<int64_t> ids;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kWrite, [&]() -> Status {
    return AddStereoExamplesIn(class_id, examples, &ids);
  }));
  return ids;
}

Status SqliteStore::AddStereoExamplesIn(int64_t class_id,
                                        const std::vector<StereoExample>& examples,
                                        std::vector<int64_t>* ids) {
  ids->clear();
  SILHOUETTE_RETURN_IF_ERROR(ClassMustExist(db_, class_id));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement add,
      Statement::Prepare(db_,
                         "INSERT INTO stereo_examples (class_id, colours, scale_m, matches, "
                         "boundary, created_unix_ms, silhouette_scale_m, "
                         "region_silhouette_scale_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"));
  const int64_t now = NowUnixMs();
  for (const StereoExample& e : examples) {
    SILHOUETTE_RETURN_IF_ERROR(add.BindInt(1, class_id));
    SILHOUETTE_RETURN_IF_ERROR(add.BindBlob(2, internal::EncodeColours(e.colour)));
    SILHOUETTE_RETURN_IF_ERROR(add.BindDouble(3, e.scale_m));
    SILHOUETTE_RETURN_IF_ERROR(add.BindInt(4, e.matches));
    SILHOUETTE_RETURN_IF_ERROR(add.BindBlob(5, internal::EncodePoints(e.boundary)));
    SILHOUETTE_RETURN_IF_ERROR(add.BindInt(6, now));
    SILHOUETTE_RETURN_IF_ERROR(add.BindDouble(7, e.silhouette_scale_m));
    SILHOUETTE_RETURN_IF_ERROR(add.BindDouble(8, e.region_silhouette_scale_m));
    SILHOUETTE_RETURN_IF_ERROR(add.Run());
    ids->push_back(sqlite3_last_insert_rowid(db_));
  }
  return Status::Ok();
}

Result<std::vector<StereoSignature>> SqliteStore::LoadStereoSignatures() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<StereoSignature> out;
  SILHOUETTE_RETURN_IF_ERROR(InTransaction(Transaction::kRead, [&]() -> Status {
    SILHOUETTE_ASSIGN_OR_RETURN(out, LoadStereoSignaturesIn());
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<StereoSignature>> SqliteStore::LoadStereoSignaturesIn() {
  std::vector<StereoSignature> out;
  SILHOUETTE_ASSIGN_OR_RETURN(
      Statement select,
      Statement::Prepare(db_,
                         "SELECT s.id, s.class_id, c.name, s.colours, s.scale_m, s.matches, "
                         "s.boundary, s.silhouette_scale_m, s.region_silhouette_scale_m "
                         "FROM stereo_examples s "
                         "JOIN classes c ON s.class_id = c.id ORDER BY s.class_id, s.id"));
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select.Step());
    if (!row) break;
    const int64_t id = select.ColumnInt(0);
    const int64_t class_id = select.ColumnInt(1);
    if (out.empty() || out.back().class_id != class_id) {
      out.push_back(StereoSignature{class_id, select.ColumnText(2), {}});
    }
    const std::string row_name = "stereo_examples row " + std::to_string(id);
    StereoExample e;
    SILHOUETTE_ASSIGN_OR_RETURN(
        e.colour, internal::DecodeColours(
                      select.ColumnBlob(3),
                      internal::BlobLocation{"stereo_examples", std::to_string(id), "colours"}));
    e.scale_m = select.ColumnDouble(4);
    e.matches = static_cast<int>(select.ColumnInt(5));
    e.silhouette_scale_m = select.ColumnDouble(7);
    e.region_silhouette_scale_m = select.ColumnDouble(8);
    SILHOUETTE_ASSIGN_OR_RETURN(
        e.boundary, internal::DecodePoints(
                        select.ColumnBlob(6),
                        internal::BlobLocation{"stereo_examples", std::to_string(id), "boundary"}));
    // A stored row the store itself would not accept was not written by it.
    const Status valid = internal::ValidateStereoExamples({e});
    if (!valid.ok()) return Status::DataLoss(row_name + ": " + valid.message());
    out.back().examples.push_back(std::move(e));
  }
  return out;
}

}  // namespace silhouette
