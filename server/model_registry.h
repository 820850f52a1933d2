// The trained models the server recognises with, swapped atomically as classes are
// trained or deleted, so a request sees either the old or the new model set, never a
// mix, and recognition never waits for training. Thread-safe.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "silhouette/classify/class_model.h"

namespace silhouette {

using ModelSet = std::vector<std::shared_ptr<const ClassModel>>;

class ModelRegistry {
 public:
  // The current set; stays valid (and unchanged) for as long as the caller holds it.
  std::shared_ptr<const ModelSet> Snapshot() const;
  void ReplaceAll(ModelSet models);
  // Adds the model, or replaces the one of the same class_id.
  void Put(std::shared_ptr<const ClassModel> model);
  void Remove(int64_t class_id);

 private:
  mutable std::mutex mu_;  // guards current_ (the pointer, not the immutable set)
  std::shared_ptr<const ModelSet> current_ = std::make_shared<const ModelSet>();
};

}  // namespace silhouette
