#include "tools/eval/range_splits.h"

#include <algorithm>

#include "tools/sim/random_streams.h"

namespace silhouette::eval {

const char* SplitName(EvalSplit split) { return split == EvalSplit::kDev ? "dev" : "test"; }

std::optional<EvalSplit> ParseSplit(const std::string& name) {
  if (name == "dev") return EvalSplit::kDev;
  if (name == "test") return EvalSplit::kTest;
  return std::nullopt;
}

const char* RoleName(MeshRole role) {
  switch (role) {
    case MeshRole::kTrain:
      return "train";
    case MeshRole::kDevTest:
      return "dev-test";
    case MeshRole::kTestTest:
      return "test-test";
  }
  return "?";
}

MeshRole StreamRole(EvalSplit split, bool train) {
  if (train) return MeshRole::kTrain;
  return split == EvalSplit::kDev ? MeshRole::kDevTest : MeshRole::kTestTest;
}

const std::vector<std::string>& PersonModels(MeshRole role) {
  // Widths (catalogue, cm) in brackets.
  static const std::vector<std::string> train = {
      "person/Reallusion__girlStanding/girlStanding.obj",        // 41.0
      "person/Reallusion__female01/female01.obj",                // 46.6
      "person/Reallusion__female02/female02.obj",                // 53.0
      "person/Reallusion__male03/male03.obj",                    // 55.7
      "person/Scopia__mannequinBrunette/mannequinBrunette.obj",  // 58.5
      "person/Reallusion__holdingMale01/holdingMale01.obj",      // 62.7
      "person/Reallusion__male02/male02.obj",                    // 80.6
  };
  static const std::vector<std::string> dev_test = {
      "person/Reallusion__holdingFemale01/holdingFemale01.obj",                      // 43.5
      "person/KatorLegaz__female-01-casual-clothing/female-01-casual-clothing.obj",  // 47.5
      "person/Reallusion__boyStanding/boyStanding.obj",                              // 56.9
      "person/Scopia__mannequinMale/mannequinMale.obj",                              // 71.3
  };
  static const std::vector<std::string> test_test = {
      "person/Reallusion__female03/female03.obj",                // 52.0
      "person/KatorLegaz__male-01-suit/male-01-suit.obj",        // 55.9
      "person/Reallusion__male01/male01.obj",                    // 61.0
      "person/Reallusion__holdingFemale02/holdingFemale02.obj",  // 67.6
  };
  switch (role) {
    case MeshRole::kTrain:
      return train;
    case MeshRole::kDevTest:
      return dev_test;
    case MeshRole::kTestTest:
      return test_test;
  }
  return train;
}

MeshRole ClutterRole(int position_in_class) {
  const int k = position_in_class % 4;
  return k < 2 ? MeshRole::kTrain : k == 2 ? MeshRole::kDevTest : MeshRole::kTestTest;
}

std::vector<std::string> ClutterModels(const sim::MeshCatalog& catalog,
                                       const std::vector<std::string>& classes, MeshRole role) {
  std::vector<std::string> out;
  for (const std::string& cls : classes) {
    std::vector<std::string> ids = catalog.ModelIds(cls);
    std::sort(ids.begin(), ids.end());
    for (size_t i = 0; i < ids.size(); ++i) {
      if (ClutterRole(static_cast<int>(i)) == role) out.push_back(ids[i]);
    }
  }
  return out;
}

uint64_t StreamSeed(uint64_t seed, EvalSplit split, bool train, int index) {
  // The test split's evaluation stream is in its second draw (tag ...7E58): the first
  // (...7E57) had its misses looked at, so its scans no longer report (docs/EVALUATION_RANGE.md).
  const uint64_t tag = split == EvalSplit::kDev ? (train ? 0xDE7A11ull : 0xDE7E57ull)
                                                : (train ? 0x7E57A11ull : 0x7E577E58ull);
  return sim::SplitMix64(sim::SplitMix64(seed ^ sim::SplitMix64(tag)) +
                         static_cast<uint64_t>(index));
}

}  // namespace silhouette::eval
