// How one DescriptorModel maps onto a `models` row and its `eigenspaces` row, in both
// back ends (schemas: sqlite/sqlite_schema.cc, postgres/pg_schema.cc): the SQL, its
// parameters, the decoding of a row. The parameters assume validation.h's ValidateModel
// passed; decoding checks every column and returns DataLoss naming the table, row id and
// column, so a corrupt row never crashes. Pure functions: thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "model_store/sql/sql_value.h"
#include "silhouette/classify/class_model.h"

namespace silhouette::internal {

// Parameters: ModelParams'; returns the new row's id.
extern const char kInsertModelSql[];
// Parameters: EigenspaceParams'.
extern const char kInsertEigenspaceSql[];
// The active version's rows of every class with their eigenspaces, by class id then
// descriptor. Columns: those of ActiveModelRow, then DecodeModelRow's.
extern const char kSelectActiveModelsSql[];

// Every stored version's rows of class ?1, oldest version first, then by descriptor.
// Columns: kSelectActiveModelsSql's, then m.created_unix_ms (kVersionCreatedColumn) and
// c.active_version (kVersionActiveColumn).
extern const char kSelectVersionsSql[];
extern const int kVersionCreatedColumn;
extern const int kVersionActiveColumn;
// Makes version ?2 of class ?1 active when that version is stored (one row changed);
// changes nothing otherwise.
extern const char kActivateVersionSql[];
// Removes the `models` rows (their eigenspaces by cascade) of every version of class ?1
// but its ?2 newest and the active one.
extern const char kPruneVersionsSql[];

// `calibration` is the version's (ClassModel::calibration), the same on each of its rows.
SqlParams ModelParams(int64_t class_id, int64_t version, const DescriptorModel& model,
                      const CombinedCalibration& calibration, const std::string& svm_yaml,
                      int64_t created_unix_ms);
SqlParams EigenspaceParams(int64_t model_id, const EigenCssSpace& space);

// The class columns of a kSelectActiveModelsSql row, and its version's calibration.
struct ActiveModelRow {
  int64_t model_id = 0;
  int64_t class_id = 0;
  std::string class_name;
  int64_t version = 0;
  CombinedCalibration calibration;
};
Result<ActiveModelRow> ReadActiveModelRow(const SqlRow& row);
// Appends one decoded row to `models`, rows of one class version in a row (the order of
// kSelectActiveModelsSql and kSelectVersionsSql): a new ClassModel when the class or
// the version changes, else one more descriptor of the last.
void AppendModelRow(const ActiveModelRow& head, DescriptorModel descriptor,
                    std::vector<ClassModel>* models);
// The same for a kSelectVersionsSql row of one class, with its version's creation time
// and the class's active version (its kVersionCreatedColumn, kVersionActiveColumn).
void AppendVersionRow(const ActiveModelRow& head, DescriptorModel descriptor,
                      int64_t created_unix_ms, int64_t active_version,
                      std::vector<ModelVersion>* versions);
Result<DescriptorModel> DecodeModelRow(const SqlRow& row);

// Checks the model (validation.h's ValidateModel) and gives its SVMs as OpenCV ml YAML,
// one per descriptor, for ModelParams. InvalidArgument naming the descriptor when an SVM
// is not trained. Slow (OpenCV's writer): call it before taking the store's lock.
Result<std::vector<std::string>> SerializeSvms(const ClassModel& model);

}  // namespace silhouette::internal
