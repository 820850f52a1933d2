#include "model_store/sql/class_rows.h"

#include <utility>

namespace silhouette::internal {
namespace {

constexpr char kSelectClassesSql[] = R"sql(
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

}  // namespace

Result<std::vector<ClassInfo>> QueryClasses(SqlSession& session, const ClassFilter& filter) {
  std::string sql = kSelectClassesSql;
  SqlParams params;
  switch (filter.by) {
    case ClassFilter::By::kAll:
      sql += std::string(" ORDER BY c.name") + session.dialect().byte_order;
      break;
    case ClassFilter::By::kId:
      sql += " WHERE c.id = ?1";
      params.push_back(SqlInt(filter.id));
      break;
    case ClassFilter::By::kName:
      sql += " WHERE c.name = ?1";
      params.push_back(SqlText(filter.name));
      break;
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows, session.Query(sql.c_str(), params));
  std::vector<ClassInfo> out;
  for (const SqlRow& r : rows) {
    ClassInfo info;
    info.id = r.Int(0);
    info.name = r.Text(1);
    info.description = r.Text(2);
    info.created_unix_ms = r.Int(3);
    info.active_version = r.Int(4);
    info.active_cv_auc = r.Double(5);  // NULL (untrained) reads as 0
    info.active_target_fp_rate = r.Double(6);
    info.active_expected_recall = r.Double(7);
    info.num_examples = static_cast<int>(r.Int(8));
    info.num_positive_contours = static_cast<int>(r.Int(9));
    info.num_negative_contours = static_cast<int>(r.Int(10));
    info.num_stereo_examples = static_cast<int>(r.Int(11));
    out.push_back(std::move(info));
  }
  return out;
}

Status ClassMustExist(SqlSession& session, int64_t class_id, ClassLock lock) {
  const std::string sql =
      std::string("SELECT 1 FROM classes WHERE id = ?1") +
      (lock == ClassLock::kForRows ? session.dialect().lock_class_for_rows : "");
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows, session.Query(sql.c_str(), {SqlInt(class_id)}));
  if (rows.empty()) return Status::NotFound("class id " + std::to_string(class_id) + ": not found");
  return Status::Ok();
}

}  // namespace silhouette::internal
