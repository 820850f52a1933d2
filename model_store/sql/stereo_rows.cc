#include "model_store/sql/stereo_rows.h"

#include <limits>
#include <string>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {

const char kInsertStereoExampleSql[] =
    "INSERT INTO stereo_examples (class_id, colours, scale_m, matches, boundary, "
    "created_unix_ms, silhouette_scale_m, region_silhouette_scale_m) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) RETURNING id";

const char kSelectStereoExamplesSql[] =
    "SELECT s.id, s.class_id, c.name, s.colours, s.scale_m, s.matches, s.boundary, "
    "s.silhouette_scale_m, s.region_silhouette_scale_m FROM stereo_examples s "
    "JOIN classes c ON s.class_id = c.id "
    "ORDER BY s.class_id, s.id";

SqlParams StereoExampleParams(int64_t class_id, const StereoExample& example,
                              int64_t created_unix_ms) {
  return {SqlInt(class_id),
          SqlBytes(EncodeColours(example.colour)),
          SqlReal(example.scale_m),
          SqlInt(example.matches),
          SqlBytes(EncodePoints(example.boundary)),
          SqlInt(created_unix_ms),
          SqlReal(example.silhouette_scale_m),
          SqlReal(example.region_silhouette_scale_m)};
}

Result<StereoExample> DecodeStereoRow(const SqlRow& row) {
  const int64_t id = row.Int(0);
  StereoExample e;
  SILHOUETTE_ASSIGN_OR_RETURN(
      e.colour,
      DecodeColours(row.Blob(3), BlobLocation{"stereo_examples", std::to_string(id), "colours"}));
  e.scale_m = row.Double(4);
  const int64_t matches = row.Int(5);
  if (matches < 0 || matches > std::numeric_limits<int>::max()) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) +
                            " column matches: out of range");
  }
  e.matches = static_cast<int>(matches);
  e.silhouette_scale_m = row.Double(7);
  e.region_silhouette_scale_m = row.Double(8);
  SILHOUETTE_ASSIGN_OR_RETURN(
      e.boundary,
      DecodePoints(row.Blob(6), BlobLocation{"stereo_examples", std::to_string(id), "boundary"}));
  // A stored row the store itself would not accept was not written by it.
  const Status valid = ValidateStereoExamples({e});
  if (!valid.ok()) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) + ": " + valid.message());
  }
  return e;
}

}  // namespace silhouette::internal
