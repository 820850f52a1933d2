// First start: when the store holds no class at all, the server imports the shipped
// class file (models/person.class, the person model that tools/models/build-person-model.sh
// trains from the mesh people), so a fresh server recognises persons at once. An import
// is one store write, so the server still starts in about a second.
#pragma once

#include <string>

#include "server/core/service_core.h"

namespace silhouette {

// Returns OK without doing anything when the store already has a class; else
// ServiceCore::ImportClass's errors (NotFound naming the file when it is missing).
Status ImportSeedClassIfEmpty(ServiceCore& core, const std::string& class_file);

}  // namespace silhouette
