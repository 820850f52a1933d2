// The parts of ExportClass / ImportClass (model_store.h) that do not depend on the back
// end, shared by SqliteStore and PostgresStore. Pure functions: thread-safe.
#pragma once

#include <string>
#include <vector>

#include "model_store/model_store.h"

namespace silhouette::internal {

// Validates a bundle as ImportClass takes it (the name, description, examples, stereo
// examples and model, with the single calls' messages) and serialises its model's SVMs
// (empty when it has none), before the store's lock is taken.
Result<std::vector<std::string>> PrepareImport(const ClassBundle& bundle);

// Moves the stereo examples and the active model of class `class_id` out of everything
// the store loaded into `bundle`.
void TakeClassParts(int64_t class_id, std::vector<StereoSignature> stereo,
                    std::vector<ClassModel> models, ClassBundle* bundle);

}  // namespace silhouette::internal
