#include "model_store/postgres/pg_contour_rows.h"

#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {

Result<int64_t> InsertExample(PgConnection& conn, int64_t class_id, const NewExample& example,
                              int64_t created_unix_ms) {
  PgParams e;
  e.AddInt(class_id);
  e.AddText(example.source);
  e.AddInt(created_unix_ms);
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult example_row,
                              conn.Exec("INSERT INTO examples (class_id, source, created_unix_ms) "
                                        "VALUES ($1, $2, $3) RETURNING id",
                                        e));
  const int64_t example_id = example_row.Int(0, 0);
  for (const StoredContour& contour : example.contours) {
    PgParams c;
    c.AddInt(example_id);
    c.AddInt(contour.view_index);
    c.AddInt(contour.positive ? 1 : 0);
    c.AddBytes(EncodePoints(contour.points));
    SILHOUETTE_ASSIGN_OR_RETURN(
        const PgResult contour_row,
        conn.Exec("INSERT INTO example_contours (example_id, view_index, positive, points) "
                  "VALUES ($1, $2, $3, $4) RETURNING id",
                  c));
    for (const auto& [kind, vector] : contour.features) {
      SILHOUETTE_RETURN_IF_ERROR(InsertFeature(conn, {contour_row.Int(0, 0), kind, vector}));
    }
  }
  return example_id;
}

Status InsertFeature(PgConnection& conn, const ContourFeature& feature) {
  PgParams row;
  row.AddInt(feature.contour_id);
  row.AddInt(static_cast<int64_t>(feature.kind));
  row.AddInt(feature.vector.size());
  row.AddBytes(EncodeVector(feature.vector));
  // DO NOTHING: a vector stored earlier (from the original scan) stays authoritative.
  return conn
      .Exec(
          "INSERT INTO contour_features (contour_id, descriptor, dims, vector) "
          "VALUES ($1, $2, $3, $4) ON CONFLICT DO NOTHING",
          row)
      .status();
}

Result<std::vector<StoredContour>> SelectContours(PgConnection& conn, int64_t class_id) {
  PgParams id;
  id.AddInt(class_id);
  SILHOUETTE_ASSIGN_OR_RETURN(
      const PgResult rows,
      conn.Exec("SELECT ec.id, ec.view_index, ec.positive, ec.points, ec.example_id "
                "FROM example_contours ec JOIN examples e ON ec.example_id = e.id "
                "WHERE e.class_id = $1 ORDER BY ec.id",
                id));
  std::vector<StoredContour> contours;
  std::unordered_map<int64_t, size_t> index_of;
  for (int i = 0; i < rows.rows(); ++i) {
    const int64_t contour_id = rows.Int(i, 0);
    const int64_t view = rows.Int(i, 1);
    if (view < 0 || view > std::numeric_limits<int>::max()) {
      return Status::DataLoss("example_contours row " + std::to_string(contour_id) +
                              " column view_index: out of range");
    }
    StoredContour contour;
    contour.id = contour_id;
    contour.view_index = static_cast<int>(view);
    contour.positive = rows.Int(i, 2) != 0;
    contour.example_id = rows.Int(i, 4);
    SILHOUETTE_ASSIGN_OR_RETURN(
        contour.points,
        DecodePoints(rows.Bytes(i, 3),
                     BlobLocation{"example_contours", std::to_string(contour_id), "points"}));
    index_of[contour_id] = contours.size();
    contours.push_back(std::move(contour));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      const PgResult features,
      conn.Exec("SELECT cf.contour_id, cf.descriptor, cf.dims, cf.vector "
                "FROM contour_features cf "
                "JOIN example_contours ec ON cf.contour_id = ec.id "
                "JOIN examples e ON ec.example_id = e.id "
                "WHERE e.class_id = $1 ORDER BY cf.contour_id, cf.descriptor",
                id));
  for (int i = 0; i < features.rows(); ++i) {
    const int64_t contour_id = features.Int(i, 0);
    const int64_t descriptor = features.Int(i, 1);
    const int64_t dims = features.Int(i, 2);
    const std::string key = "(contour " + std::to_string(contour_id) + ", descriptor " +
                            std::to_string(descriptor) + ")";
    if (!KnownDescriptor(descriptor)) {
      return Status::DataLoss("contour_features row " + key + " column descriptor: unknown");
    }
    if (dims < 0) return Status::DataLoss("contour_features row " + key + " column dims: negative");
    const auto at = index_of.find(contour_id);
    if (at == index_of.end()) continue;  // not reachable: one snapshot, the same contours
    SILHOUETTE_ASSIGN_OR_RETURN(
        FeatureVector vector,
        DecodeVector(features.Bytes(i, 3), dims, BlobLocation{"contour_features", key, "vector"}));
    contours[at->second].features[static_cast<DescriptorKind>(descriptor)] = std::move(vector);
  }
  return contours;
}

Result<std::vector<NewExample>> SelectExamples(PgConnection& conn, int64_t class_id) {
  PgParams id;
  id.AddInt(class_id);
  SILHOUETTE_ASSIGN_OR_RETURN(
      const PgResult sources,
      conn.Exec("SELECT id, source FROM examples WHERE class_id = $1 ORDER BY id", id));
  std::vector<NewExample> examples;
  std::unordered_map<int64_t, size_t> example_at;
  for (int i = 0; i < sources.rows(); ++i) {
    example_at[sources.Int(i, 0)] = examples.size();
    examples.push_back(NewExample{.source = sources.Text(i, 1), .contours = {}});
  }
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StoredContour> contours, SelectContours(conn, class_id));
  for (StoredContour& c : contours) {
    const auto at = example_at.find(c.example_id);
    if (at == example_at.end()) continue;  // not reachable: one snapshot, the same class
    examples[at->second].contours.push_back(std::move(c));
  }
  // An example whose contours all went (never written so) would not import.
  std::erase_if(examples, [](const NewExample& e) { return e.contours.empty(); });
  return examples;
}

}  // namespace silhouette::internal
