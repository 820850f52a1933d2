// How one StereoExample maps onto a `stereo_examples` row of the PostgreSQL store: the
// SQL, its parameters, the decoding of a row. The colours blob is SqliteStore's layout
// (per region R, G, B, area fraction, palette index as float64, blob_codec.h), so rows
// mean the same in both stores. Decoding returns DataLoss naming the row and column, and
// refuses a row the store itself would not have accepted (ValidateStereoExamples).
// Pure functions: thread-safe.
#pragma once

#include <cstdint>

#include "model_store/postgres/pg_connection.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette::internal {

// Parameters: StereoExampleParams'; returns the new row's id.
extern const char kPgInsertStereoExampleSql[];
// Every stereo example with its class name, by class id then id. Columns: id, class_id,
// class name, then DecodeStereoRow's.
extern const char kPgSelectStereoExamplesSql[];

// REQUIRES: ValidateStereoExamples passed.
PgParams StereoExampleParams(int64_t class_id, const StereoExample& example,
                             int64_t created_unix_ms);
// Row `row` of a kPgSelectStereoExamplesSql result.
Result<StereoExample> DecodeStereoRow(const PgResult& result, int row);

}  // namespace silhouette::internal
