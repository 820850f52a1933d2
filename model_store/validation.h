// What the model store accepts before it writes: names, descriptions, examples and models
// are checked up front, so a transaction never starts on data it would reject halfway
// and nothing non-finite reaches the disk. Errors are InvalidArgument naming the field
// ("class.name: empty", "examples[2].contours[0].points: empty"). Pure: thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model_store/model_store.h"

namespace silhouette::internal {

// Non-empty, at most 128 bytes, well-formed UTF-8 without control characters
// (C0, DEL, C1). `field` names the value in the message.
Status ValidateName(const std::string& field, const std::string& name);
// At most 4096 bytes of well-formed UTF-8 without NUL.
Status ValidateDescription(const std::string& text);
// Sources are names; contours have view_index >= 0, points, and finite non-empty
// features of known descriptors.
Status ValidateExamples(const std::vector<NewExample>& examples);
// Known descriptors, finite non-empty vectors, positive contour ids.
Status ValidateContourFeatures(const std::vector<ContourFeature>& features);
// At least one descriptor, each known and once; finite numbers; consistent sizes
// (SVM input = eigenspace basis size when there is one).
Status ValidateModel(const ClassModel& model);

// 1 or 2 colour regions with colours in [0, 255] and area fractions in [0, 1], a
// positive finite scale, matches >= 0, a boundary of 3 or more points.
Status ValidateStereoExamples(const std::vector<StereoExample>& examples);

// Retention: at least one version kept ("keep_versions: ...").
Status ValidateKeepVersions(int keep);
// NotFound "class id C: version V: not found", for a version that is not stored.
Status VersionNotFound(int64_t class_id, int64_t version);

// `value` is a DescriptorKind this library implements.
bool KnownDescriptor(int64_t value);

}  // namespace silhouette::internal
