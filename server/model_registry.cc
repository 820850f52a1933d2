#include "server/model_registry.h"

#include <algorithm>

namespace silhouette {

std::shared_ptr<const ModelSet> ModelRegistry::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return current_;
}

void ModelRegistry::ReplaceAll(ModelSet models) {
  auto next = std::make_shared<const ModelSet>(std::move(models));
  std::lock_guard<std::mutex> lock(mu_);
  current_ = std::move(next);
}

void ModelRegistry::Put(std::shared_ptr<const ClassModel> model) {
  std::lock_guard<std::mutex> lock(mu_);
  ModelSet next = *current_;
  auto it = std::find_if(next.begin(), next.end(),
                         [&](const auto& m) { return m->class_id == model->class_id; });
  if (it != next.end()) {
    *it = std::move(model);
  } else {
    next.push_back(std::move(model));
  }
  current_ = std::make_shared<const ModelSet>(std::move(next));
}

void ModelRegistry::Remove(int64_t class_id) {
  std::lock_guard<std::mutex> lock(mu_);
  ModelSet next;
  for (const auto& m : *current_) {
    if (m->class_id != class_id) next.push_back(m);
  }
  current_ = std::make_shared<const ModelSet>(std::move(next));
}

}  // namespace silhouette
