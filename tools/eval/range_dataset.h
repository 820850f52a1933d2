// The data of the range evaluation (Stiene 2006 sec. 5): seeded mesh rooms
// (tools/sim/mesh_scenes.h) with one person each, scanned by the virtual 3DLS under the
// chosen protocol (range_protocol.h), the person's points marked from the scan's ground
// truth, and the contours of the segmented range images labelled positive (mostly the
// person) or negative. Meshes and seeds of each stream come from the fixed splits of
// range_splits.h. Free functions: thread-compatible; MakeRangeScan may run on many threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/range_image/range_image.h"
#include "silhouette/synth/synthetic_scanner.h"
#include "tools/eval/range_protocol.h"
#include "tools/eval/range_splits.h"
#include "tools/sim/mesh_catalog.h"

namespace silhouette::eval {

struct RangeSceneOptions {
  // The sensor (range_protocol.h): the 3DLS, the 64-beam lidar or the depth camera, with
  // their conditions (then points_per_line, lines, min_range_m and max_range_m are not
  // used).
  Sensor sensor = Sensor::k3dls;
  LidarConditions lidar;
  DepthCameraConditions depth_camera;
  // Scanner resolution (sec. 1.2: 181/361/721 points per line, 250/500 lines). Smaller
  // grids make quick runs and tests.
  int points_per_line = 361;
  int lines = 500;
  // Objects per room, the person included: the other objects give the negatives.
  int objects = 6;
  // Paper protocol: persons face the scanner within +-heading_spread ("frontal",
  // sec. 5); the wild protocol's is WildConditions::heading_spread.
  Angle heading_spread = Degrees(30);
  // Persons within this range (m): the paper's scans are of an ordinary room.
  double min_range_m = 1.5;
  double max_range_m = 6.0;
  // The scan conditions (kPaper: the paper's; kWild: users' scans) and their figures.
  Protocol protocol = Protocol::kPaper;
  WildConditions wild;
  // Which meshes and seeds (range_splits.h): decisions on kDev, kTest run to report.
  EvalSplit split = EvalSplit::kDev;

  // OK, or InvalidArgument naming the bad field.
  Status Validate() const;
};

// One generated scan with the class's points marked.
struct RangeScan {
  // scan.scan.pose: the scanner's world pose under kPaper, identity under kWild (not
  // given); true_pose is always the world pose (for the height cuts of Fig. 9).
  SyntheticScan scan;
  Pose true_pose;
  std::vector<uint8_t> marked;  // per scan cell: 1 = the person
  std::string person_model;     // MeshModel::id of the person
  double capture_ms = 0;        // scene build and ray casting
  // The scene's conditions, for reports and tests.
  double person_height_m = 0;  // placed (scaled) height
  bool carrying = false;       // holds a cup or bottle
  bool in_contact = false;     // touches a wall or an object
  bool has_ceiling = false;
  double floor_tilt_deg = 0;
  double occluded_fraction = 0;  // of the person's cells, hidden by other objects (kWild)
  double person_range_m = 0;     // horizontal distance of the person's base from the sensor
  bool outdoor = false;          // an open outdoor space (kLidar64)
};

// Scan number `index` of the training (train = true) or test stream of options.split,
// seeded by StreamSeed: every room holds exactly one person of the stream's models and
// other objects of non-person classes, all of the stream's mesh role. kPaper: the person
// is never occluded; kWild: scenes hiding more than wild.max_person_occlusion of it are
// drawn again (up to 20 times, then FailedPrecondition). Errors of MakeMeshScene and
// Capture.
Result<RangeScan> MakeRangeScan(const sim::MeshCatalog& catalog, const RangeSceneOptions& options,
                                bool train, int index, uint64_t seed);

// Per cell: 1 when the cell's ground truth is an object of `class_name`.
std::vector<uint8_t> MarkClass(const SyntheticScan& scan, const std::string& class_name);

// How much of a contour is the marked object (through the pixel-to-point map).
struct ContourTruth {
  double fraction = -1;  // marked / pixels with a point inside the contour; -1: none
  double coverage = 0;   // marked pixels inside / marked pixels of the whole image
  // The brief's rule for test contours: "most of the pixels inside come from the
  // object".
  bool positive() const { return fraction >= 0.5; }
};
ContourTruth MeasureContourTruth(const Contour& contour, const RangeImage& image,
                                 const std::vector<uint8_t>& marked);

// Occlusion of Fig. 9: the marked points below (from_below) or above a height are made
// invalid and unmarked, `fraction` of the object's vertical extent (world z through
// scan.pose) cut away. fraction in [0, 1); 0 leaves the scan as it is.
void CutAway(Scan& scan, std::vector<uint8_t>& marked, double fraction, bool from_below);

}  // namespace silhouette::eval
