#include "model_store/sql/contour_rows.h"

#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {

Result<int64_t> InsertExample(SqlSession& session, int64_t class_id, const NewExample& example,
                              int64_t created_unix_ms) {
  SILHOUETTE_ASSIGN_OR_RETURN(
      const int64_t example_id,
      InsertReturningId(session,
                        "INSERT INTO examples (class_id, source, "
                        "created_unix_ms) VALUES (?1, ?2, ?3) RETURNING id",
                        {SqlInt(class_id), SqlText(example.source), SqlInt(created_unix_ms)}));
  for (const StoredContour& contour : example.contours) {
    SILHOUETTE_ASSIGN_OR_RETURN(
        const int64_t contour_id,
        InsertReturningId(
            session,
            "INSERT INTO example_contours (example_id, view_index, positive, "
            "points) VALUES (?1, ?2, ?3, ?4) RETURNING id",
            {SqlInt(example_id), SqlInt(contour.view_index), SqlInt(contour.positive ? 1 : 0),
             SqlBytes(EncodePoints(contour.points))}));
    for (const auto& [kind, vector] : contour.features) {
      SILHOUETTE_RETURN_IF_ERROR(InsertFeature(session, {contour_id, kind, vector}));
    }
  }
  return example_id;
}

Status InsertFeature(SqlSession& session, const ContourFeature& feature) {
  // DO NOTHING: a vector stored earlier (from the original scan) stays authoritative.
  return session
      .Execute(
          "INSERT INTO contour_features (contour_id, descriptor, dims, vector) "
          "VALUES (?1, ?2, ?3, ?4) ON CONFLICT DO NOTHING",
          {SqlInt(feature.contour_id), SqlInt(static_cast<int64_t>(feature.kind)),
           SqlInt(feature.vector.size()), SqlBytes(EncodeVector(feature.vector))})
      .status();
}

Result<std::vector<StoredContour>> SelectContours(SqlSession& session, int64_t class_id) {
  const SqlParams id = {SqlInt(class_id)};
  SILHOUETTE_ASSIGN_OR_RETURN(
      const SqlRows rows,
      session.Query("SELECT ec.id, ec.view_index, ec.positive, ec.points, ec.example_id "
                    "FROM example_contours ec JOIN examples e ON ec.example_id = e.id "
                    "WHERE e.class_id = ?1 ORDER BY ec.id",
                    id));
  std::vector<StoredContour> contours;
  std::unordered_map<int64_t, size_t> index_of;
  for (const SqlRow& row : rows) {
    const int64_t contour_id = row.Int(0);
    const int64_t view = row.Int(1);
    if (view < 0 || view > std::numeric_limits<int>::max()) {
      return Status::DataLoss("example_contours row " + std::to_string(contour_id) +
                              " column view_index: out of range");
    }
    StoredContour contour;
    contour.id = contour_id;
    contour.view_index = static_cast<int>(view);
    contour.positive = row.Int(2) != 0;
    contour.example_id = row.Int(4);
    SILHOUETTE_ASSIGN_OR_RETURN(
        contour.points,
        DecodePoints(row.Blob(3),
                     BlobLocation{"example_contours", std::to_string(contour_id), "points"}));
    index_of[contour_id] = contours.size();
    contours.push_back(std::move(contour));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      const SqlRows features,
      session.Query("SELECT cf.contour_id, cf.descriptor, cf.dims, cf.vector "
                    "FROM contour_features cf "
                    "JOIN example_contours ec ON cf.contour_id = ec.id "
                    "JOIN examples e ON ec.example_id = e.id "
                    "WHERE e.class_id = ?1 ORDER BY cf.contour_id, cf.descriptor",
                    id));
  for (const SqlRow& feature : features) {
    const int64_t contour_id = feature.Int(0);
    const int64_t descriptor = feature.Int(1);
    const int64_t dims = feature.Int(2);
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
        DecodeVector(feature.Blob(3), dims, BlobLocation{"contour_features", key, "vector"}));
    contours[at->second].features[static_cast<DescriptorKind>(descriptor)] = std::move(vector);
  }
  return contours;
}

Result<std::vector<NewExample>> SelectExamples(SqlSession& session, int64_t class_id) {
  SILHOUETTE_ASSIGN_OR_RETURN(
      const SqlRows sources,
      session.Query("SELECT id, source FROM examples WHERE class_id = ?1 ORDER BY id",
                    {SqlInt(class_id)}));
  std::vector<NewExample> examples;
  std::unordered_map<int64_t, size_t> example_at;
  for (const SqlRow& source : sources) {
    example_at[source.Int(0)] = examples.size();
    examples.push_back(NewExample{.source = source.Text(1), .contours = {}});
  }
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<StoredContour> contours,
                              SelectContours(session, class_id));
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
