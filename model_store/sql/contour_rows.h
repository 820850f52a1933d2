// The training examples of the store: `examples`, `example_contours` and
// `contour_features` rows, written and read back. Blobs in blob_codec.h's layout;
// decoding returns DataLoss naming table, row and column, so a corrupt row never
// crashes. Not thread-safe: runs on the store's session, under its mutex, inside its
// transaction (reads of several statements: one snapshot).
#pragma once

#include <cstdint>
#include <vector>

#include "model_store/model_store.h"
#include "model_store/sql/sql_session.h"

namespace silhouette::internal {

// Inserts `example` of `class_id` with its contours and their features; returns its id.
// REQUIRES: ValidateExamples passed.
Result<int64_t> InsertExample(SqlSession& session, int64_t class_id, const NewExample& example,
                              int64_t created_unix_ms);

// Keeps `feature` of a stored contour; a (contour, descriptor) pair already stored keeps
// its vector. REQUIRES: the contour exists; ValidateContourFeatures passed.
Status InsertFeature(SqlSession& session, const ContourFeature& feature);

// Every contour of the class's examples by id, with its features.
Result<std::vector<StoredContour>> SelectContours(SqlSession& session, int64_t class_id);

// The class's examples oldest first, each with its contours in stored order (ids are
// this store's); an example without contours is left out.
Result<std::vector<NewExample>> SelectExamples(SqlSession& session, int64_t class_id);

}  // namespace silhouette::internal
