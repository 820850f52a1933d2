// How one StereoExample maps onto a `stereo_examples` row, in both back ends: the SQL,
// its parameters, the decoding of a row. The colours blob holds per region R, G, B, area
// fraction and palette index as float64 (blob_codec.h). Decoding returns DataLoss naming
// the row and column, and refuses a row the store itself would not have accepted
// (ValidateStereoExamples). Pure functions: thread-safe.
#pragma once

#include <cstdint>

#include "model_store/sql/sql_value.h"
#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette::internal {

// Parameters: StereoExampleParams'; returns the new row's id.
extern const char kInsertStereoExampleSql[];
// Every stereo example with its class name, by class id then id. Columns: id, class_id,
// class name, then DecodeStereoRow's.
extern const char kSelectStereoExamplesSql[];

// REQUIRES: ValidateStereoExamples passed.
SqlParams StereoExampleParams(int64_t class_id, const StereoExample& example,
                              int64_t created_unix_ms);
// A kSelectStereoExamplesSql row.
Result<StereoExample> DecodeStereoRow(const SqlRow& row);

}  // namespace silhouette::internal
