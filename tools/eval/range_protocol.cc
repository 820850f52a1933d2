#include "tools/eval/range_protocol.h"

namespace silhouette::eval {

const char* ProtocolName(Protocol protocol) {
  return protocol == Protocol::kPaper ? "paper" : "wild";
}

std::optional<Protocol> ParseProtocol(const std::string& name) {
  if (name == "paper") return Protocol::kPaper;
  if (name == "wild") return Protocol::kWild;
  return std::nullopt;
}

void ApplyProtocol(Protocol protocol, Angle paper_heading_spread, const WildConditions& wild,
                   sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner) {
  if (protocol == Protocol::kPaper) {
    scene->heading_spread = paper_heading_spread;
    scene->occlude_required = false;
    return;
  }
  scene->heading_spread = wild.heading_spread;
  scene->floor = sim::FloorShape::kTilted;
  scene->max_floor_tilt = wild.max_floor_tilt;
  scene->scanner_follows_floor = true;
  scene->ceiling_probability = wild.ceiling_probability;
  scene->occlude_required = true;
  scene->required_short_probability = wild.short_probability;
  scene->carry_probability = wild.carry_probability;
  scene->required_contact_probability = wild.contact_probability;
  scanner->mixed_pixel_max_share = wild.mixed_pixel_max_share;
  scanner->dropout_probability = wild.dropout_probability;
  scanner->range_noise_per_m = wild.range_noise_per_m;
}

}  // namespace silhouette::eval
