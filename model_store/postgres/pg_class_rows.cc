#include "model_store/postgres/pg_class_rows.h"

#include <utility>

namespace silhouette::internal {

Result<std::vector<ClassInfo>> QueryClasses(PgConnection& conn, ClassFilter filter, int64_t id,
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
  static const std::string kAll = kSelect + " ORDER BY c.name COLLATE \"C\"";
  static const std::string kById = kSelect + " WHERE c.id = $1";
  static const std::string kByName = kSelect + " WHERE c.name = $1";
  PgParams params;
  if (filter == ClassFilter::kById) params.AddInt(id);
  if (filter == ClassFilter::kByName) params.AddText(name);
  const std::string& sql = filter == ClassFilter::kAll    ? kAll
                           : filter == ClassFilter::kById ? kById
                                                          : kByName;
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult r, conn.Exec(sql.c_str(), params));
  std::vector<ClassInfo> out;
  for (int i = 0; i < r.rows(); ++i) {
    ClassInfo info;
    info.id = r.Int(i, 0);
    info.name = r.Text(i, 1);
    info.description = r.Text(i, 2);
    info.created_unix_ms = r.Int(i, 3);
    info.active_version = r.Int(i, 4);
    info.active_cv_auc = r.Double(i, 5);  // NULL (untrained) reads as 0
    info.active_target_fp_rate = r.Double(i, 6);
    info.active_expected_recall = r.Double(i, 7);
    info.num_examples = static_cast<int>(r.Int(i, 8));
    info.num_positive_contours = static_cast<int>(r.Int(i, 9));
    info.num_negative_contours = static_cast<int>(r.Int(i, 10));
    info.num_stereo_examples = static_cast<int>(r.Int(i, 11));
    out.push_back(std::move(info));
  }
  return out;
}

Status ClassMustExist(PgConnection& conn, int64_t class_id, bool lock) {
  PgParams id;
  id.AddInt(class_id);
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult r,
                              conn.Exec(lock ? "SELECT 1 FROM classes WHERE id = $1 FOR KEY SHARE"
                                             : "SELECT 1 FROM classes WHERE id = $1",
                                        id));
  if (r.rows() == 0)
    return Status::NotFound("class id " + std::to_string(class_id) + ": not found");
  return Status::Ok();
}

}  // namespace silhouette::internal
