#include "model_store/postgres/pg_stereo_rows.h"

#include <limits>
#include <string>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {

const char kPgInsertStereoExampleSql[] =
    "INSERT INTO stereo_examples (class_id, colours, scale_m, matches, boundary, "
    "created_unix_ms, silhouette_scale_m, region_silhouette_scale_m) "
    "VALUES ($1, $2, $3, $4, $5, $6, $7, $8) RETURNING id";

const char kPgSelectStereoExamplesSql[] =
    "SELECT s.id, s.class_id, c.name, s.colours, s.scale_m, s.matches, s.boundary, "
    "s.silhouette_scale_m, s.region_silhouette_scale_m FROM stereo_examples s "
    "JOIN classes c ON s.class_id = c.id "
    "ORDER BY s.class_id, s.id";

PgParams StereoExampleParams(int64_t class_id, const StereoExample& example,
                             int64_t created_unix_ms) {
  PgParams row;
  row.AddInt(class_id);
  row.AddBytes(EncodeColours(example.colour));
  row.AddDouble(example.scale_m);
  row.AddInt(example.matches);
  row.AddBytes(EncodePoints(example.boundary));
  row.AddInt(created_unix_ms);
  row.AddDouble(example.silhouette_scale_m);
  row.AddDouble(example.region_silhouette_scale_m);
  return row;
}

Result<StereoExample> DecodeStereoRow(const PgResult& result, int row) {
  const int64_t id = result.Int(row, 0);
  StereoExample e;
  SILHOUETTE_ASSIGN_OR_RETURN(
      e.colour, DecodeColours(result.Bytes(row, 3),
                              BlobLocation{"stereo_examples", std::to_string(id), "colours"}));
  e.scale_m = result.Double(row, 4);
  const int64_t matches = result.Int(row, 5);
  if (matches < 0 || matches > std::numeric_limits<int>::max()) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) +
                            " column matches: out of range");
  }
  e.matches = static_cast<int>(matches);
  e.silhouette_scale_m = result.Double(row, 7);
  e.region_silhouette_scale_m = result.Double(row, 8);
  SILHOUETTE_ASSIGN_OR_RETURN(
      e.boundary, DecodePoints(result.Bytes(row, 6),
                               BlobLocation{"stereo_examples", std::to_string(id), "boundary"}));
  // A stored row the store itself would not accept was not written by it.
  const Status valid = ValidateStereoExamples({e});
  if (!valid.ok()) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) + ": " + valid.message());
  }
  return e;
}

}  // namespace silhouette::internal
