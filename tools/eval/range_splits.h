// The fixed development and test splits of the range evaluation (docs/EVALUATION_RANGE.md):
// which person and clutter meshes and which seeds each of the four scan streams uses.
//   dev-train, test-train: the training meshes (kTrain);
//   dev-test:              the development evaluation meshes (kDevTest);
//   test-test:             the test evaluation meshes (kTestTest).
// No mesh has two roles, so neither evaluation sees a person, chair or table the class was
// trained on, and the test split's meshes are never looked at while developing. Every
// stream draws its seeds from its own tag (StreamSeed), so no two streams share a scan.
// Decisions are made on the dev split; the test split is run to report.
// Free functions of constant tables: thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tools/sim/mesh_catalog.h"

namespace silhouette::eval {

enum class EvalSplit { kDev, kTest };
enum class MeshRole { kTrain, kDevTest, kTestTest };

const char* SplitName(EvalSplit split);  // "dev", "test"
std::optional<EvalSplit> ParseSplit(const std::string& name);
const char* RoleName(MeshRole role);  // "train", "dev-test", "test-test"

// The role whose meshes a stream uses: training streams kTrain, the test stream of the
// dev split kDevTest, of the test split kTestTest.
MeshRole StreamRole(EvalSplit split, bool train);

// The standing persons of meshes_sweethome3d (meshes_modelnet_samples holds none; sitting
// and lying models are not the class), split by hand, stratified by width (arm and leg
// pose) and so that each role holds one "holding" pose: 7 train, 4 dev-test, 4 test-test.
const std::vector<std::string>& PersonModels(MeshRole role);

// Clutter and carried-object meshes: per class, the catalogue's models sorted by id,
// position i goes to kTrain when i % 4 < 2, kDevTest when i % 4 == 2, kTestTest when
// i % 4 == 3 (a class of one model, the robot, is training only).
MeshRole ClutterRole(int position_in_class);
// The models of `classes` in `catalog` whose role is `role`, class by class.
std::vector<std::string> ClutterModels(const sim::MeshCatalog& catalog,
                                       const std::vector<std::string>& classes, MeshRole role);

// Seed of scan `index` of a stream: SplitMix64 of (seed, the stream's tag, index), the
// tags one per (split, train). The test streams use index 0.. for Table 1 and
// kDetectionScanOffset + s for the detection scans.
uint64_t StreamSeed(uint64_t seed, EvalSplit split, bool train, int index);
inline constexpr int kDetectionScanOffset = 1000000;

}  // namespace silhouette::eval
