#include "model_store/sql/model_rows.h"

#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {

const char kInsertModelSql[] =
    "INSERT INTO models (class_id, version, descriptor, kernel, c, gamma, degree, coef0, "
    "threshold, cv_auc, cv_accuracy, positives, negatives, score_sign, feature_mean, "
    "feature_scale, svm, created_unix_ms, calibration_threshold, calibration_target_fp_rate, "
    "calibration_cv_fp_rate, calibration_expected_recall, calibration_positives, "
    "calibration_negatives) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
    "?19, ?20, ?21, ?22, ?23, ?24) RETURNING id";

const char kInsertEigenspaceSql[] =
    "INSERT INTO eigenspaces (model_id, centring, rows, cols, basis, class_mean, "
    "singular_values) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";

// The columns of a decoded model row (Column below), shared by the two selects.
#define SILHOUETTE_MODEL_COLUMNS                                                       \
  "m.id, m.class_id, c.name, m.version, "                                              \
  "m.descriptor, m.kernel, m.c, m.gamma, m.degree, m.coef0, m.threshold, m.cv_auc, "   \
  "m.cv_accuracy, m.positives, m.negatives, m.score_sign, m.feature_mean, "            \
  "m.feature_scale, m.svm, "                                                           \
  "e.model_id, e.centring, e.rows, e.cols, e.basis, e.class_mean, e.singular_values, " \
  "m.calibration_threshold, m.calibration_target_fp_rate, m.calibration_cv_fp_rate, "  \
  "m.calibration_expected_recall, m.calibration_positives, m.calibration_negatives"

const char kSelectActiveModelsSql[] =
    "SELECT " SILHOUETTE_MODEL_COLUMNS
    " FROM classes c JOIN models m ON m.class_id = c.id AND m.version = c.active_version "
    "LEFT JOIN eigenspaces e ON e.model_id = m.id "
    "ORDER BY c.id, m.descriptor";

const char kSelectVersionsSql[] = "SELECT " SILHOUETTE_MODEL_COLUMNS
                                  ", m.created_unix_ms, c.active_version "
                                  "FROM classes c JOIN models m ON m.class_id = c.id "
                                  "LEFT JOIN eigenspaces e ON e.model_id = m.id "
                                  "WHERE c.id = ?1 ORDER BY m.version, m.descriptor";

#undef SILHOUETTE_MODEL_COLUMNS

const char kActivateVersionSql[] =
    "UPDATE classes SET active_version = ?2 WHERE id = ?1 AND EXISTS "
    "(SELECT 1 FROM models m WHERE m.class_id = ?1 AND m.version = ?2)";

const char kPruneVersionsSql[] =
    "DELETE FROM models WHERE class_id = ?1 "
    "AND version <> (SELECT active_version FROM classes WHERE id = ?1) "
    "AND version NOT IN (SELECT DISTINCT version FROM models WHERE class_id = ?1 "
    "ORDER BY version DESC LIMIT ?2)";

namespace {

// Column numbers of kSelectActiveModelsSql.
enum Column : int {
  kModelId = 0,
  kClassId,
  kClassName,
  kVersion,
  kDescriptor,
  kKernel,
  kC,
  kGamma,
  kDegree,
  kCoef0,
  kThreshold,
  kCvAuc,
  kCvAccuracy,
  kPositives,
  kNegatives,
  kScoreSign,
  kFeatureMean,
  kFeatureScale,
  kSvm,
  kEigenModelId,  // NULL without an eigenspace
  kCentring,
  kRows,
  kCols,
  kBasis,
  kClassMean,
  kSingularValues,
  kCalibrationThreshold,
  kCalibrationTargetFpRate,
  kCalibrationCvFpRate,
  kCalibrationExpectedRecall,
  kCalibrationPositives,
  kCalibrationNegatives,
  kVersionCreated,  // kSelectVersionsSql only
  kVersionActive,
};

// Builds "<table> row <id> column <column>: <what>" errors for one model row.
class RowErrors {
 public:
  explicit RowErrors(int64_t model_id) : row_(std::to_string(model_id)) {}
  Status Bad(const char* table, const char* column, const std::string& what) const {
    return Status::DataLoss(std::string(table) + " row " + row_ + " column " + column + ": " +
                            what);
  }
  BlobLocation At(const char* table, const char* column) const { return {table, row_, column}; }

 private:
  std::string row_;
};

Result<double> FiniteColumn(const SqlRow& row, int col, const char* name, const RowErrors& e) {
  const double v = row.Double(col);
  if (!std::isfinite(v)) return e.Bad("models", name, "not finite");
  return v;
}

Result<int> IntColumn(const SqlRow& row, int col, int64_t lo, int64_t hi, const char* table,
                      const char* name, const RowErrors& e) {
  const int64_t v = row.Int(col);
  if (v < lo || v > hi) return e.Bad(table, name, std::to_string(v) + " out of range");
  return static_cast<int>(v);
}

Result<EigenCssSpace> DecodeEigenspace(const SqlRow& row, const RowErrors& e) {
  constexpr int64_t kIntMax = std::numeric_limits<int>::max();
  SILHOUETTE_ASSIGN_OR_RETURN(const int centring,
                              IntColumn(row, kCentring, 0, 1, "eigenspaces", "centring", e));
  SILHOUETTE_ASSIGN_OR_RETURN(const int rows,
                              IntColumn(row, kRows, 1, kIntMax, "eigenspaces", "rows", e));
  SILHOUETTE_ASSIGN_OR_RETURN(const int cols,
                              IntColumn(row, kCols, 1, kIntMax, "eigenspaces", "cols", e));
  SILHOUETTE_ASSIGN_OR_RETURN(Eigen::MatrixXd basis, DecodeMatrix(row.Blob(kBasis), rows, cols,
                                                                  e.At("eigenspaces", "basis")));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Eigen::VectorXd class_mean,
      DecodeVector(row.Blob(kClassMean), rows, e.At("eigenspaces", "class_mean")));
  SILHOUETTE_ASSIGN_OR_RETURN(
      Eigen::VectorXd singular_values,
      DecodeVector(row.Blob(kSingularValues), cols, e.At("eigenspaces", "singular_values")));
  Result<EigenCssSpace> space =
      EigenCssSpace::FromParts(static_cast<EigenCssSpace::Centring>(centring), std::move(basis),
                               std::move(class_mean), std::move(singular_values));
  if (!space.ok()) return e.Bad("eigenspaces", "basis", space.status().message());
  return space;
}

}  // namespace

SqlParams ModelParams(int64_t class_id, int64_t version, const DescriptorModel& model,
                      const CombinedCalibration& calibration, const std::string& svm_yaml,
                      int64_t created_unix_ms) {
  const SvmClassifier::Selection& s = model.svm.selection();
  return {SqlInt(class_id),
          SqlInt(version),
          SqlInt(static_cast<int64_t>(model.kind)),
          SqlInt(static_cast<int64_t>(s.kernel)),
          SqlReal(s.c),
          SqlReal(s.gamma),
          SqlInt(s.degree),
          SqlReal(s.coef0),
          SqlReal(s.threshold),
          SqlReal(s.cv_auc),
          SqlReal(s.cv_accuracy),
          SqlInt(model.positives),
          SqlInt(model.negatives),
          SqlReal(model.svm.score_sign()),
          SqlBytes(EncodeVector(model.svm.feature_mean())),
          SqlBytes(EncodeVector(model.svm.feature_scale())),
          SqlText(svm_yaml),
          SqlInt(created_unix_ms),
          SqlReal(calibration.threshold),
          SqlReal(calibration.target_fp_rate),
          SqlReal(calibration.cv_fp_rate),
          SqlReal(calibration.expected_recall),
          SqlInt(calibration.positives),
          SqlInt(calibration.negatives)};
}

SqlParams EigenspaceParams(int64_t model_id, const EigenCssSpace& space) {
  return {SqlInt(model_id),
          SqlInt(static_cast<int64_t>(space.centring())),
          SqlInt(space.basis().rows()),
          SqlInt(space.basis().cols()),
          SqlBytes(EncodeMatrix(space.basis())),
          SqlBytes(EncodeVector(space.class_mean())),
          SqlBytes(EncodeVector(space.singular_values()))};
}

const int kVersionCreatedColumn = kVersionCreated;
const int kVersionActiveColumn = kVersionActive;

namespace {

// The class version a row belongs to, without its descriptors yet.
ClassModel ModelOfRow(const ActiveModelRow& head) {
  return ClassModel{.class_id = head.class_id,
                    .class_name = head.class_name,
                    .version = head.version,
                    .descriptors = {},
                    .calibration = head.calibration};
}

}  // namespace

void AppendModelRow(const ActiveModelRow& head, DescriptorModel descriptor,
                    std::vector<ClassModel>* models) {
  if (models->empty() || models->back().class_id != head.class_id ||
      models->back().version != head.version) {
    models->push_back(ModelOfRow(head));
  }
  models->back().descriptors.push_back(std::move(descriptor));
}

void AppendVersionRow(const ActiveModelRow& head, DescriptorModel descriptor,
                      int64_t created_unix_ms, int64_t active_version,
                      std::vector<ModelVersion>* versions) {
  if (versions->empty() || versions->back().model.version != head.version) {
    versions->push_back(ModelVersion{.model = ModelOfRow(head),
                                     .created_unix_ms = created_unix_ms,
                                     .active = head.version == active_version});
  }
  versions->back().model.descriptors.push_back(std::move(descriptor));
}

Result<ActiveModelRow> ReadActiveModelRow(const SqlRow& row) {
  constexpr int64_t kIntMax = std::numeric_limits<int>::max();
  const RowErrors e(row.Int(kModelId));
  ActiveModelRow out{
      row.Int(kModelId), row.Int(kClassId), row.Text(kClassName), row.Int(kVersion), {}};
  CombinedCalibration& c = out.calibration;
  SILHOUETTE_ASSIGN_OR_RETURN(c.threshold,
                              FiniteColumn(row, kCalibrationThreshold, "calibration_threshold", e));
  SILHOUETTE_ASSIGN_OR_RETURN(c.target_fp_rate, FiniteColumn(row, kCalibrationTargetFpRate,
                                                             "calibration_target_fp_rate", e));
  SILHOUETTE_ASSIGN_OR_RETURN(c.cv_fp_rate,
                              FiniteColumn(row, kCalibrationCvFpRate, "calibration_cv_fp_rate", e));
  SILHOUETTE_ASSIGN_OR_RETURN(c.expected_recall, FiniteColumn(row, kCalibrationExpectedRecall,
                                                              "calibration_expected_recall", e));
  for (const double share : {c.target_fp_rate, c.cv_fp_rate, c.expected_recall}) {
    if (share < 0 || share > 1) return e.Bad("models", "calibration", "a rate outside [0, 1]");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(c.positives, IntColumn(row, kCalibrationPositives, 0, kIntMax,
                                                     "models", "calibration_positives", e));
  SILHOUETTE_ASSIGN_OR_RETURN(c.negatives, IntColumn(row, kCalibrationNegatives, 0, kIntMax,
                                                     "models", "calibration_negatives", e));
  return out;
}

Result<DescriptorModel> DecodeModelRow(const SqlRow& row) {
  constexpr int64_t kIntMax = std::numeric_limits<int>::max();
  const RowErrors e(row.Int(kModelId));
  const int64_t descriptor = row.Int(kDescriptor);
  if (!KnownDescriptor(descriptor)) {
    return e.Bad("models", "descriptor", "unknown descriptor " + std::to_string(descriptor));
  }
  SvmClassifier::Selection s;
  SILHOUETTE_ASSIGN_OR_RETURN(const int kernel,
                              IntColumn(row, kKernel, 0, 2, "models", "kernel", e));
  s.kernel = static_cast<Kernel>(kernel);
  SILHOUETTE_ASSIGN_OR_RETURN(s.c, FiniteColumn(row, kC, "c", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.gamma, FiniteColumn(row, kGamma, "gamma", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.degree, IntColumn(row, kDegree, 0, kIntMax, "models", "degree", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.coef0, FiniteColumn(row, kCoef0, "coef0", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.threshold, FiniteColumn(row, kThreshold, "threshold", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.cv_auc, FiniteColumn(row, kCvAuc, "cv_auc", e));
  SILHOUETTE_ASSIGN_OR_RETURN(s.cv_accuracy, FiniteColumn(row, kCvAccuracy, "cv_accuracy", e));
  SILHOUETTE_ASSIGN_OR_RETURN(const int positives,
                              IntColumn(row, kPositives, 0, kIntMax, "models", "positives", e));
  SILHOUETTE_ASSIGN_OR_RETURN(const int negatives,
                              IntColumn(row, kNegatives, 0, kIntMax, "models", "negatives", e));
  SILHOUETTE_ASSIGN_OR_RETURN(const double score_sign,
                              FiniteColumn(row, kScoreSign, "score_sign", e));

  std::optional<EigenCssSpace> eigenspace;
  if (!row.IsNull(kEigenModelId)) {
    SILHOUETTE_ASSIGN_OR_RETURN(eigenspace, DecodeEigenspace(row, e));
  }
  // With an eigenspace the SVM reads its projections: one value per basis vector.
  const int64_t dims = eigenspace ? eigenspace->basis_size() : -1;
  SILHOUETTE_ASSIGN_OR_RETURN(Eigen::VectorXd mean, DecodeVector(row.Blob(kFeatureMean), dims,
                                                                 e.At("models", "feature_mean")));
  if (mean.size() == 0) return e.Bad("models", "feature_mean", "empty");
  SILHOUETTE_ASSIGN_OR_RETURN(
      Eigen::VectorXd scale,
      DecodeVector(row.Blob(kFeatureScale), mean.size(), e.At("models", "feature_scale")));
  Result<SvmClassifier> svm =
      SvmClassifier::FromParts(row.Text(kSvm), std::move(mean), std::move(scale), score_sign, s);
  if (!svm.ok()) return e.Bad("models", "svm", svm.status().message());
  return DescriptorModel{.kind = static_cast<DescriptorKind>(descriptor),
                         .eigenspace = std::move(eigenspace),
                         .svm = std::move(svm).value(),
                         .positives = positives,
                         .negatives = negatives};
}

// The validated model's SVMs as OpenCV ml YAML, one per descriptor.
Result<std::vector<std::string>> SerializeSvms(const ClassModel& model) {
  SILHOUETTE_RETURN_IF_ERROR(internal::ValidateModel(model));
  std::vector<std::string> svm_yaml;
  for (size_t i = 0; i < model.descriptors.size(); ++i) {
    svm_yaml.push_back(model.descriptors[i].svm.SerializeModel());
    if (svm_yaml.back().empty()) {
      return Status::InvalidArgument("model.descriptors[" + std::to_string(i) +
                                     "].svm: not trained (nothing to serialise)");
    }
  }
  return svm_yaml;
}

}  // namespace silhouette::internal
