#include "model_store/pg_stereo_rows.h"

#include <limits>
#include <string>

#include "model_store/blob_codec.h"
#include "model_store/validation.h"

namespace silhouette::internal {
namespace {

// Colour regions as float64 quintuples (R, G, B, area fraction, palette index), the
// layout of SqliteStore's stereo_examples.colours.
constexpr int kColourFields = 5;

Eigen::VectorXd EncodeColours(const ColourDescriptor& colour) {
  Eigen::VectorXd v(kColourFields * static_cast<Eigen::Index>(colour.regions.size()));
  for (size_t r = 0; r < colour.regions.size(); ++r) {
    const ColourDescriptor::Region& region = colour.regions[r];
    v.segment<kColourFields>(kColourFields * r) << region.mean(0), region.mean(1), region.mean(2),
        region.area_fraction, region.palette_index;
  }
  return v;
}

Result<ColourDescriptor> DecodeColours(std::span<const uint8_t> bytes, int64_t id) {
  const int64_t values = static_cast<int64_t>(bytes.size() / sizeof(double));
  if (values != kColourFields && values != 2 * kColourFields) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) + " column colours: " +
                            std::to_string(bytes.size()) + " bytes, not 1 or 2 regions");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      const Eigen::VectorXd v,
      DecodeVector(bytes, values, BlobLocation{"stereo_examples", std::to_string(id), "colours"}));
  ColourDescriptor colour;
  for (int64_t r = 0; r < values / kColourFields; ++r) {
    ColourDescriptor::Region region;
    region.mean = v.segment<3>(kColourFields * r);
    region.area_fraction = v(kColourFields * r + 3);
    region.palette_index = static_cast<int>(v(kColourFields * r + 4));
    colour.regions.push_back(region);
  }
  return colour;
}

}  // namespace

const char kPgInsertStereoExampleSql[] =
    "INSERT INTO stereo_examples (class_id, colours, scale_m, matches, boundary, "
    "created_unix_ms, silhouette_scale_m) VALUES ($1, $2, $3, $4, $5, $6, $7) RETURNING id";

const char kPgSelectStereoExamplesSql[] =
    "SELECT s.id, s.class_id, c.name, s.colours, s.scale_m, s.matches, s.boundary, "
    "s.silhouette_scale_m FROM stereo_examples s JOIN classes c ON s.class_id = c.id "
    "ORDER BY s.class_id, s.id";

PgParams StereoExampleParams(int64_t class_id, const StereoExample& example,
                             int64_t created_unix_ms) {
  PgParams row;
  row.AddInt(class_id);
  row.AddBytes(EncodeVector(EncodeColours(example.colour)));
  row.AddDouble(example.scale_m);
  row.AddInt(example.matches);
  row.AddBytes(EncodePoints(example.boundary));
  row.AddInt(created_unix_ms);
  row.AddDouble(example.silhouette_scale_m);
  return row;
}

Result<StereoExample> DecodeStereoRow(const PgResult& result, int row) {
  const int64_t id = result.Int(row, 0);
  StereoExample e;
  SILHOUETTE_ASSIGN_OR_RETURN(e.colour, DecodeColours(result.Bytes(row, 3), id));
  e.scale_m = result.Double(row, 4);
  const int64_t matches = result.Int(row, 5);
  if (matches < 0 || matches > std::numeric_limits<int>::max()) {
    return Status::DataLoss("stereo_examples row " + std::to_string(id) +
                            " column matches: out of range");
  }
  e.matches = static_cast<int>(matches);
  e.silhouette_scale_m = result.Double(row, 7);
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
