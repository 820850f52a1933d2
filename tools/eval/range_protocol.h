// The scan conditions of the range evaluation. kPaper is Stiene 2006 sec. 5's friendly
// setting (frontal persons, never occluded, a level scanner whose pose is known, clean
// edges); kWild is what users' scans look like: any heading, a floor tilted up to 5 deg
// under a scanner that leans with it and whose pose is not given (identity), ceilings in
// about half the rooms, the person up to half hidden by other objects, carrying a cup or a
// bottle, short persons, persons touching walls and furniture, mixed pixels at depth
// edges, dropouts and noise growing with range. WildConditions holds the figures; they
// are applied by ApplyProtocol to the scene and scanner parameters. Plain data: thread-safe.
#pragma once

#include <optional>
#include <string>

#include "silhouette/core/angle.h"
#include "silhouette/synth/synthetic_scanner.h"
#include "tools/sim/mesh_scenes.h"

namespace silhouette::eval {

enum class Protocol { kPaper, kWild };

const char* ProtocolName(Protocol protocol);  // "paper", "wild"
std::optional<Protocol> ParseProtocol(const std::string& name);

struct WildConditions {
  // Persons face any way (the paper's are frontal within +-30 deg).
  Angle heading_spread = Degrees(180);
  // A ramp or an uneven building: up to 5 deg, under a robot standing on it.
  Angle max_floor_tilt = Degrees(5);
  // Halls and rooms seen through a door have no ceiling in view.
  double ceiling_probability = 0.5;
  // Other objects may stand in front of the person, hiding up to this share of its
  // rendered pixels (scenes hiding more are drawn again).
  double max_person_occlusion = 0.5;
  // Children and short adults: standing meshes scaled to 1.0-1.5 m in a quarter of the
  // scans.
  double short_probability = 0.25;
  // A cup or bottle held at hand height in a third of the scans.
  double carry_probability = 0.33;
  // Leaning on a wall or standing at a table in a third of the scans.
  double contact_probability = 0.33;
  // Sensor effects: half-footprint mixes at depth edges; 3 % lost returns; sigma
  // 1 cm + 2.5 mm per metre (2.5 cm at 6 m).
  double mixed_pixel_max_share = 0.5;
  double dropout_probability = 0.03;
  double range_noise_per_m = 0.0025;
};

// Sets the fields of `scene` and `scanner` that `protocol` fixes (kPaper: the persons'
// heading spread of `paper_heading_spread`, nothing else changed from the defaults).
void ApplyProtocol(Protocol protocol, Angle paper_heading_spread, const WildConditions& wild,
                   sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner);

}  // namespace silhouette::eval
