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
#include "silhouette/detect/segmenter.h"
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

// The sensor the scans are taken with: the paper's 3DLS (SyntheticScanner::Params'
// defaults, 0.5 m above the floor, 180 deg ahead), or a 64-beam spinning lidar
// (SyntheticScanner::Params::Hdl64e(), 360 deg) on a car roof, in the same rooms and in
// open outdoor spaces.
enum class Sensor { k3dls, kLidar64, kDepthCamera };
const char* SensorName(Sensor sensor);  // "3dls", "lidar64", "depthcam"
std::optional<Sensor> ParseSensor(const std::string& name);

struct LidarConditions {
  // The KITTI car's HDL-64E is 1.73 m above the road (Geiger et al., Vision meets
  // Robotics: the KITTI dataset, IJRR 2013, Fig. 3): a person's head at about sensor
  // height, most of the body in the upper block's denser beams.
  double mount_height_m = 1.73;
  // Persons (and clutter) from 2 m (nearer, the lowest beam, 24.3 deg down, meets the
  // ground 3.8 m out, so only the upper body is seen) to 15 m: the range asked of the
  // sensor's person detection.
  double min_range_m = 2.0;
  double max_range_m = 15.0;
  // Share of the scans in open outdoor spaces (no walls, no ceiling; objects anywhere
  // around the sensor in a square of outdoor_min_size_m..outdoor_max_size_m a side); the
  // rest in the rooms of the 3DLS scans, centred on the sensor. Drawn per scan from its
  // seed.
  double outdoor_share = 0.5;
  double outdoor_min_size_m = 30.0;
  double outdoor_max_size_m = 50.0;
  // Objects in an outdoor space, the person included: more clutter than a room, since
  // the space is larger (cars are not in the mesh catalogue: furniture and the robot
  // stand in for street clutter).
  int outdoor_objects = 10;
  // The pipeline's least contour area (ContourExtractor::Params::min_area_px, at 4 px per
  // degree) for this sensor's scans: a 1.6 m person 15 m away covers about 90 px there,
  // below the 3DLS rooms' 150 px (chosen for persons within 6 m). Decided on the dev
  // split: at 150 px no person beyond 10 m gave a contour.
  double min_contour_area_px = 60;
};

// A Kinect-class depth camera (SyntheticScanner::Params::DepthCamera(), 640 x 480,
// 62.7 x 49 deg) on a mobile robot, level, in the 3DLS rooms: what a robot's head camera
// or a fixed depth camera in a room gives, a frame in the optical layout of PCL's Kinect
// clouds once converted to the scanner frame.
struct DepthCameraConditions {
  // About a service robot's head camera (a TurtleBot's sits at 0.4-0.5 m, a PR2's at
  // 1.2-1.6 m): from 1 m a standing adult is whole in the 49 deg tall image from about
  // 2.2 m out; nearer, the feet or the head leave the frame.
  double mount_height_m = 1.0;
  // Persons from 1.5 m (a cut person, as a camera near people sees them) to 4.5 m, the
  // camera's range.
  double min_range_m = 1.5;
  double max_range_m = 4.3;
  // Object centres within this of the optical axis (the image's half-width is 31 deg),
  // so the person is mostly in the frame.
  Angle max_azimuth = Degrees(24);
};

// The segmentation cascade's parameters for scans of `sensor` (training, test contours
// and the detector alike): the library's defaults for the 3DLS; for kLidar64 the least
// contour area of `lidar`.
Segmenter::Params SegmenterParamsFor(Sensor sensor, const LidarConditions& lidar);

// Sets the fields of `scene` and `scanner` that `protocol` fixes (kPaper: the persons'
// heading spread of `paper_heading_spread`, nothing else changed from the defaults).
void ApplyProtocol(Protocol protocol, Angle paper_heading_spread, const WildConditions& wild,
                   sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner);

// kLidar64: `scanner` becomes Params::Hdl64e() (call before ApplyProtocol, which adds
// the wild protocol's sensor effects to it), the scene is centred on it at lidar.mount_height_m,
// objects all around within lidar.min_range_m..max_range_m; `outdoor`: an open space of
// lidar.outdoor_objects objects, no walls, no ceiling. kDepthCamera: `scanner` becomes
// Params::DepthCamera() at camera.mount_height_m, objects within camera's ranges and
// azimuth (the wild protocol then sets its own dropouts, mixed pixels and range noise).
// k3dls: nothing changes.
void ApplySensor(Sensor sensor, const LidarConditions& lidar, const DepthCameraConditions& camera,
                 bool outdoor, sim::MeshSceneParams* scene, SyntheticScanner::Params* scanner);

}  // namespace silhouette::eval
