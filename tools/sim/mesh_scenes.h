// Seeded rooms furnished with real CAD meshes (MeshCatalog) for the virtual 3DLS scanner
// of silhouette/synth: the analytic room of SyntheticScene (floor flat, tilted
// or uneven; four walls; ceiling) plus placed mesh instances behind an EmbreeGeometry as
// scene.external. Scan a sample with SyntheticScanner::Capture(sample.scene,
// sample.scanner_pose, seed); the scan's instance ids and instance_class then name the
// placed objects (`objects` below).
//
// Layout: the scanner stands at the world origin facing +x (yaw 0), scanner_height_m
// above the floor, pitched by scanner_pitch; the room's back wall is 0.5-1.5 m behind
// it (or the room is centred on it: scanner_at_room_centre). Without walls the room is
// the open space objects are placed in. Objects stand upright (their z along world z) at ranges
// [min_range_m, max_range_m] and azimuths within +-max_azimuth of +x, their bases at the lowest
// floor point under their footprint (so no gap opens on a tilted floor), lifted by the model's
// elevation; footprints (the oriented boxes, plus clearance_m) never overlap and stay clearance_m
// inside the walls (required objects placed in contact: their box 0-2 cm from a wall or another
// box), but objects may hide each other from the scanner (mutual occlusion), unless required
// objects are kept visible. The scanner is level, or leans with the floor (scanner_follows_floor).
//
// Stable API for the evaluations (tools/eval): fields are only ever added.
// MakeMeshScene is a function of its arguments (same params, catalogue and seed: same
// scene); it may run on many threads (the catalogue's mesh cache is locked).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"
#include "silhouette/synth/synthetic_scanner.h"
#include "tools/sim/embree_geometry.h"
#include "tools/sim/mesh_catalog.h"
#include "tools/sim/triangle_mesh.h"

namespace silhouette::sim {

enum class FloorShape {
  kFlat,
  kTilted,  // a plane tilted by up to max_floor_tilt in a random direction
  kUneven,  // tilted as kTilted plus two sinusoidal undulations (SceneFloor)
};

struct MeshSceneParams {
  // ---- Room ----
  // Room extent along x (ahead) and y, each drawn in [min, max]. 7-10 m holds objects
  // up to max_range_m ahead; smaller rooms fit fewer objects.
  Eigen::Vector2d room_min_size_m = Eigen::Vector2d(8.0, 7.0);
  Eigen::Vector2d room_max_size_m = Eigen::Vector2d(10.0, 9.0);
  // Ceiling (and wall top) height drawn in [min, max]: ordinary rooms.
  double ceiling_min_m = 2.6;
  double ceiling_max_m = 3.2;
  bool walls = true;
  bool ceiling = true;
  // With `ceiling`, the share of rooms that get one (drawn per room); 1 = every room.
  // Below 1: rooms open above (halls, a scanner that looks out of a door).
  double ceiling_probability = 1.0;
  FloorShape floor = FloorShape::kFlat;
  // Largest tilt for kTilted/kUneven. The floor labeller (tau = 20 deg, Stiene sec. 2)
  // tolerates far more; a few degrees is what a robot on a ramp or a tilted mount sees.
  Angle max_floor_tilt = Degrees(3);
  // kUneven: amplitude of each of the two undulations, drawn in [0, max]; wavelengths
  // 1-4 m. A centimetre is rough indoor ground.
  double max_undulation_m = 0.01;

  // ---- Objects ----
  // How many objects to place (required ones included). Fewer are placed when the room
  // cannot hold them after `placement_attempts` tries each; never fewer than
  // required_classes.
  int num_objects = 5;
  // Classes drawn uniformly for the objects that are not required. The default leaves
  // out the table-top classes (cup, bottle, monitor_tv), which would stand on the floor.
  std::vector<std::string> classes = {"person",    "chair", "table", "desk",
                                      "bookshelf", "door",  "lamp",  "robot"};
  // One object of each of these is placed first (e.g. {"person"}: every scene has one).
  std::vector<std::string> required_classes;
  // The required objects' variations (each drawn per object; 0 = never, as before):
  // - scaled uniformly to a height drawn in [short_min_height_m, short_max_height_m]
  //   (children and short adults from standing adult meshes);
  double required_short_probability = 0.0;
  double short_min_height_m = 1.0;
  double short_max_height_m = 1.5;
  // - carrying a small object of carried_classes (cup, bottle) at hand height in front
  //   of or beside the body, placed as an object of its own right after its carrier
  //   (not counted in num_objects); the carrier's footprint covers it;
  double carry_probability = 0.0;
  std::vector<std::string> carried_classes = {"cup", "bottle"};
  // - placed in contact (footprint boxes 0-2 cm apart) with a wall or with another
  //   object: these required objects are placed after the others.
  double required_contact_probability = 0.0;
  // Models that may be used (MeshModel::id); empty = every model of the classes. This is
  // how an evaluation trains on some person meshes and tests on others: pass the
  // training ids here for the training scenes and the others for the test scenes. A
  // class of `classes` with no allowed model is skipped; a required one is an error.
  std::vector<std::string> model_ids;
  double min_range_m = 1.5;
  double max_range_m = 7.0;
  // Azimuth of object centres about the scanner's heading (+x). 80 deg keeps them in
  // the 180 deg field of view (sec. 1.2) with a margin.
  Angle max_azimuth = Degrees(80);
  // Headings are drawn within +-heading_spread of facing the scanner: 180 deg = any
  // heading; small values give the frontal persons of the paper's class (sec. 5).
  Angle heading_spread = Degrees(180);
  // Free space between footprints and from footprints to the walls.
  double clearance_m = 0.1;
  // false: no object is placed between the scanner and a required object (their
  // angular extents do not overlap when the other is nearer): required objects are
  // then never occluded. true: occlusion of any object by any other is allowed.
  bool occlude_required = true;
  int placement_attempts = 200;

  // ---- Scanner ----
  // Scanner height above the floor (Kurt3D carries the 3DLS at about 0.5 m).
  double scanner_height_m = 0.5;
  // REP-103 pitch: positive looks down.
  Angle scanner_pitch;
  // true: the scanner's up axis follows the floor normal under it (a robot standing on
  // the tilted floor), so the world leans by the floor's tilt in the scanner frame;
  // false: the scanner is level whatever the floor.
  bool scanner_follows_floor = false;
  // true: the room (or open space) is centred on the scanner, for a sensor that sees all
  // around (a spinning lidar; max_azimuth 180 deg); false: the back wall 0.5-1.5 m
  // behind it, as a 180 deg scanner stands. The room's draws are the same either way.
  bool scanner_at_room_centre = false;

  EmbreeGeometry::Params embree;

  // OK, or InvalidArgument naming the bad field.
  Status Validate() const;
};

// One placed mesh instance.
struct PlacedObject {
  // Instance id in the scan's ground truth (SyntheticScan::instance): 1 + index in
  // MeshSceneSample::objects (the scene has no analytic objects).
  int32_t instance_id = 0;
  std::string class_name;
  std::string model_id;  // MeshModel::id
  // World from object frame (see mesh_catalog.h: base centre of the model's box, z up,
  // x its front); rigid.
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  // The placed model's box in its object frame (scale included): x in +-size.x/2, y in
  // +-size.y/2, z in [0, size.z].
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  std::shared_ptr<const TriangleMesh> mesh;  // object frame, real size
  // Uniform scale applied to `mesh` before world_from_object (short persons); 1 = real.
  double scale = 1.0;
  // Instance id of the object carrying this one (carried_classes), 0 = none.
  int32_t carried_by = 0;
  // Placed in contact with a wall or another object (required_contact_probability).
  bool in_contact = false;

  // world_from_object * Scaling(scale): the transform of the mesh's vertices.
  Eigen::Affine3d WorldFromMesh() const;
};

struct MeshSceneSample {
  SyntheticScene scene;  // scene.external holds the placed meshes
  Pose scanner_pose;
  std::vector<PlacedObject> objects;               // objects[i].instance_id == i + 1
  std::shared_ptr<const EmbreeGeometry> geometry;  // == scene.external
  double build_seconds = 0.0;                      // wall time of the Embree build (for reports)
};

// A seeded room with objects from `catalog` (see the file comment). InvalidArgument for
// bad params, an unknown class or model id, or a required class that has no allowed
// model; FailedPrecondition when a required object cannot be placed; errors of the mesh
// readers and of EmbreeGeometry::Build.
Result<MeshSceneSample> MakeMeshScene(const MeshSceneParams& params, const MeshCatalog& catalog,
                                      uint64_t seed);

// `base` with scene.external set to an EmbreeGeometry of `instances` (replacing any
// external geometry it had): for tests and hand-made setups. Instance k gets instance
// id base.objects.size() + 1 + k. Errors of EmbreeGeometry::Build.
Result<SyntheticScene> WithMeshes(SyntheticScene base, std::vector<MeshInstance> instances,
                                  const EmbreeGeometry::Params& params = {});

}  // namespace silhouette::sim
