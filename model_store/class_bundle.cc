#include "model_store/class_bundle.h"

#include "model_store/sql/model_rows.h"
#include "model_store/validation.h"

namespace silhouette::internal {

Result<std::vector<std::string>> PrepareImport(const ClassBundle& bundle) {
  SILHOUETTE_RETURN_IF_ERROR(ValidateName("class.name", bundle.name));
  SILHOUETTE_RETURN_IF_ERROR(ValidateDescription(bundle.description));
  SILHOUETTE_RETURN_IF_ERROR(ValidateExamples(bundle.examples));
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoExamples(bundle.stereo_examples));
  if (!bundle.model) return std::vector<std::string>{};
  ClassModel unnamed = *bundle.model;
  unnamed.class_name.clear();  // the class is the bundle's, whatever the model says
  return SerializeSvms(unnamed);
}

void TakeClassParts(int64_t class_id, std::vector<StereoSignature> stereo,
                    std::vector<ClassModel> models, ClassBundle* bundle) {
  for (StereoSignature& sig : stereo) {
    if (sig.class_id == class_id) bundle->stereo_examples = std::move(sig.examples);
  }
  for (ClassModel& m : models) {
    if (m.class_id != class_id) continue;
    bundle->exported_version = m.version;
    bundle->model = std::move(m);
  }
}

}  // namespace silhouette::internal
