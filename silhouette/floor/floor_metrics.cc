#include "silhouette/floor/floor_metrics.h"

#include <algorithm>
#include <string>

namespace silhouette {
namespace {

bool Contains(const std::vector<uint32_t>& v, uint32_t c) {
  return std::find(v.begin(), v.end(), c) != v.end();
}

double Ratio(int64_t a, int64_t b) { return b > 0 ? static_cast<double>(a) / b : 0.0; }

}  // namespace

Status FloorProtocol::Validate() const {
  for (uint32_t c : ground_classes) {
    if (Contains(ignored_classes, c)) {
      return Status::InvalidArgument("FloorProtocol.ignored_classes: class " + std::to_string(c) +
                                     " is also in ground_classes");
    }
  }
  return Status::Ok();
}

double FloorScore::precision() const {
  return Ratio(true_positives, true_positives + false_positives);
}
double FloorScore::recall() const {
  return Ratio(true_positives, true_positives + false_negatives);
}
double FloorScore::f1() const {
  const double p = precision(), r = recall();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

Result<FloorScore> ScoreFloor(const std::vector<PointLabel>& labels,
                              const std::vector<uint32_t>& truth, const FloorProtocol& protocol) {
  SILHOUETTE_RETURN_IF_ERROR(protocol.Validate());
  if (labels.size() != truth.size()) {
    return Status::InvalidArgument("ScoreFloor: " + std::to_string(labels.size()) + " labels for " +
                                   std::to_string(truth.size()) + " ground-truth labels");
  }
  // Class lookups through a small table when the classes fit one (SemanticKITTI's do).
  constexpr uint32_t kTable = 1024;
  enum : uint8_t { kOther = 0, kGround = 1, kIgnored = 2 };
  std::vector<uint8_t> table(kTable, kOther);
  for (uint32_t c : protocol.ignored_classes) {
    if (c < kTable) table[c] = kIgnored;
  }
  for (uint32_t c : protocol.ground_classes) {
    if (c < kTable) table[c] = kGround;
  }
  auto kind = [&](uint32_t c) -> uint8_t {
    if (c < kTable) return table[c];
    if (Contains(protocol.ground_classes, c)) return kGround;
    return Contains(protocol.ignored_classes, c) ? kIgnored : kOther;
  };
  FloorScore s;
  for (size_t i = 0; i < labels.size(); ++i) {
    const uint8_t k = kind(truth[i] & protocol.class_mask);
    const bool floor = labels[i] == PointLabel::kFloor;
    if (k == kGround) {
      floor ? ++s.true_positives : ++s.false_negatives;
    } else if (floor) {
      k == kIgnored ? ++s.ignored : ++s.false_positives;
    }
  }
  return s;
}

}  // namespace silhouette
