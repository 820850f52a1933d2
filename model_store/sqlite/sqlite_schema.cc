// SqliteStore's schema (version 6, PRAGMA user_version = 6, application_id 'SILH'):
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
#include "model_store/sqlite/sqlite_schema.h"

#include <string>

#include "model_store/sqlite/sqlite_statement.h"

namespace silhouette::internal {
namespace {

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

}  // namespace

const int kSqliteSchemaVersion = kNumMigrations;

Result<int64_t> QueryInt(sqlite3* db, const char* sql) {
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st, Statement::Prepare(db, sql));
  SILHOUETTE_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return Status::Internal(std::string("no result from '") + sql + "'");
  return st.ColumnInt(0);
}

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

Status MigrateSqliteSchema(sqlite3* db) {
  // Again under the write lock: another process may have migrated meanwhile.
  int64_t version = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckHeader(db, &version));
  for (int64_t v = version; v < kNumMigrations; ++v) {
    const std::string step = "migration to schema version " + std::to_string(v + 1);
    SILHOUETTE_RETURN_IF_ERROR(ExecConstant(db, kMigrations[v]).WithPrefix(step));
    // PRAGMA takes no bound parameters; the number is ours, never user data.
    const std::string set_version = "PRAGMA user_version = " + std::to_string(v + 1);
    SILHOUETTE_RETURN_IF_ERROR(ExecConstant(db, set_version.c_str()).WithPrefix(step));
  }
  return Status::Ok();
}

}  // namespace silhouette::internal
