// The models the server recognises with, swapped atomically as classes are trained,
// given stereo examples or deleted, so a request sees either the old or the new model
// set, never a mix, and recognition never waits for training. One registry per kind of
// model (range ClassModel, StereoClassModel); `Model` needs an `int64_t class_id`.
// Thread-safe.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/stereo/recognise/stereo_recogniser.h"

namespace silhouette {

template <typename Model>
class ModelRegistry {
 public:
  using Set = std::vector<std::shared_ptr<const Model>>;

  // The current set; stays valid (and unchanged) for as long as the caller holds it.
  std::shared_ptr<const Set> Snapshot() const {
    std::lock_guard<std::mutex> lock(mu_);
    return current_;
  }

  void ReplaceAll(Set models) {
    auto next = std::make_shared<const Set>(std::move(models));
    std::lock_guard<std::mutex> lock(mu_);
    current_ = std::move(next);
  }

  // Adds the model, or replaces the one of the same class_id.
  void Put(std::shared_ptr<const Model> model) {
    std::lock_guard<std::mutex> lock(mu_);
    Set next = *current_;
    auto it = std::find_if(next.begin(), next.end(),
                           [&](const auto& m) { return m->class_id == model->class_id; });
    if (it != next.end()) {
      *it = std::move(model);
    } else {
      next.push_back(std::move(model));
    }
    current_ = std::make_shared<const Set>(std::move(next));
  }

  void Remove(int64_t class_id) {
    std::lock_guard<std::mutex> lock(mu_);
    Set next;
    for (const auto& m : *current_) {
      if (m->class_id != class_id) next.push_back(m);
    }
    current_ = std::make_shared<const Set>(std::move(next));
  }

 private:
  mutable std::mutex mu_;  // guards current_ (the pointer, not the immutable set)
  std::shared_ptr<const Set> current_ = std::make_shared<const Set>();
};

using ModelSet = ModelRegistry<ClassModel>::Set;

}  // namespace silhouette
