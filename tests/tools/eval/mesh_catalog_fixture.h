// A test fixture holding the shared mesh catalogue (SILHOUETTE_SHARED_DATA, read in
// place): skipped when the data is absent, failed when it is present but does not load.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tools/sim/mesh_catalog.h"

namespace silhouette::eval {

class MeshCatalogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string data = SILHOUETTE_SHARED_DATA;
    if (!std::filesystem::exists(data + "/meshes_sweethome3d/catalog.tsv")) {
      GTEST_SKIP() << "no shared data at " << data;
    }
    Result<sim::MeshCatalog> catalog = sim::MeshCatalog::LoadSharedData(data);
    ASSERT_TRUE(catalog.ok()) << catalog.status().ToString();  // present but unreadable: fail
    catalog_ = std::move(catalog).value();
  }
  sim::MeshCatalog catalog_;
};

}  // namespace silhouette::eval
