// How one DescriptorModel maps onto a `models` row and its `eigenspaces` row (schema:
// sqlite_store.cc): the SQL, the binding of its parameters, the decoding of a row.
// Binding assumes validation.h's ValidateModel passed; decoding checks every column and
// returns DataLoss naming the table, row id and column, so a corrupt row never crashes.
// Not thread-safe (statements of one connection): used under SqliteStore's mutex.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model_store/sqlite_statement.h"
#include "silhouette/classify/class_model.h"

namespace silhouette::internal {

// Parameters: BindModel's.
extern const char kInsertModelSql[];
// Parameters: BindEigenspace's.
extern const char kInsertEigenspaceSql[];
// The active version's rows of every class with their eigenspaces, by class id then
// descriptor. Columns: those of ActiveModelRow, then DecodeModelRow's.
extern const char kSelectActiveModelsSql[];

// `calibration` is the version's (ClassModel::calibration), the same on each of its rows.
Status BindModel(int64_t class_id, int64_t version, const DescriptorModel& model,
                 const CombinedCalibration& calibration, const std::string& svm_yaml,
                 int64_t created_unix_ms, Statement* insert);
Status BindEigenspace(int64_t model_id, const EigenCssSpace& space, Statement* insert);

// The class columns of a kSelectActiveModelsSql row, and its version's calibration.
struct ActiveModelRow {
  int64_t model_id = 0;
  int64_t class_id = 0;
  std::string class_name;
  int64_t version = 0;
  CombinedCalibration calibration;
};
Result<ActiveModelRow> ReadActiveModelRow(const Statement& row);
Result<DescriptorModel> DecodeModelRow(const Statement& row);

// Checks the model (validation.h's ValidateModel) and gives its SVMs as OpenCV ml YAML,
// one per descriptor, for BindModel. InvalidArgument naming the descriptor when an SVM
// is not trained. Slow (OpenCV's writer): call it before taking the store's lock.
Result<std::vector<std::string>> SerializeSvms(const ClassModel& model);

}  // namespace silhouette::internal
