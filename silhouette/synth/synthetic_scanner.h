// An analytic scene and a ray-casting model of the AIS 3DLS scanner of Stiene 2006
// sec. 1.2 (a 2D line scanner tilted step-wise: 181/361/721 points per line over 180 deg,
// 250/500 lines over 120 deg), or of a spinning multi-beam lidar (Geometry::kSpinningLidar,
// Params::Hdl64e(): one row per beam, one column per firing over a full turn, as
// RingOrganizer lays out a real sweep). It yields an organized Scan with per-point ground
// truth, for tests of every stage and the range evaluation's mesh scenes.
// Surfaces beyond its primitives (real CAD meshes) come in through ExternalGeometry.
// SyntheticScanner is immutable after construction: Capture() may run on many threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// ---- Scene (world frame, REP-103: x forward, y left, z up, metres) ----

// One term of the floor's unevenness: amplitude * sin(wave_vector . (x, y) + phase).
struct FloorUndulation {
  Eigen::Vector2d wave_vector_per_m = Eigen::Vector2d(2.0 * std::numbers::pi, 0.0);
  double amplitude_m = 0.0;
  double phase_rad = 0.0;
};

// The floor: a height field z = plane(x, y) + sum of undulations, the plane through
// `point` with up-facing `normal` (a tilted floor has a normal off the z axis).
struct SceneFloor {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // need not be unit; z > 0
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::vector<FloorUndulation> undulations;

  // World z of the floor surface under (x, y).
  double HeightAt(double x, double y) const;
};

// Four vertical walls around a rectangle (a room), up to world z `top_m`.
struct SceneWalls {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size_m = Eigen::Vector2d(10.0, 10.0);  // along the room's x and y
  Angle yaw;
  double top_m = 2.8;
};

// A ceiling plane through (0, 0, height_m) with `normal` (tilt), hit from either side.
struct SceneCeiling {
  double height_m = 2.8;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius_m = 0.1;
};
// The points within radius_m of the segment a-b (limbs).
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::UnitZ();
  double radius_m = 0.05;
};
// A capped cylinder with a vertical axis standing on `base_center`.
struct VerticalCylinder {
  Eigen::Vector3d base_center = Eigen::Vector3d::Zero();
  double radius_m = 0.2;
  double height_m = 1.0;
};
// Leave `orientation` out of a brace initialiser or give it explicitly: `{}` would
// leave Eigen's quaternion uninitialised.
struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Constant(0.25);
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world_from_box
};
using Primitive = std::variant<Sphere, Capsule, VerticalCylinder, OrientedBox>;

// One object instance (a person, a box) made of primitives; all its points share its
// instance id and class name in the ground truth.
struct SceneObject {
  std::string class_name;
  std::vector<Primitive> parts;
};

// Object geometry the analytic primitives cannot express (triangle meshes of real CAD
// models), supplied by the caller so that the library needs no ray-tracing engine
// (tools/sim has the Embree implementation). Its objects are indexed 0..num_objects()-1.
// Thread safety: Intersect() is called from every thread that runs Capture() on a scene
// holding it, so it must be safe to call concurrently (const, no hidden mutation).
class ExternalGeometry {
 public:
  struct Hit {
    double distance_m = 0.0;  // along the unit ray direction, world metres
    // World-frame unit normal of the surface at the hit (either orientation: the
    // scanner turns it to face the ray).
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    int object = 0;  // in [0, num_objects())
  };

  virtual ~ExternalGeometry() = default;

  virtual int num_objects() const = 0;
  // Ground-truth class of object `object`. REQUIRES: 0 <= object < num_objects().
  virtual std::string class_name(int object) const = 0;
  // The nearest surface the ray `origin + t * unit_dir` meets with 0 < t <= max_distance
  // (hits within a nanometre of the origin may be ignored), or nullopt.
  virtual std::optional<Hit> Intersect(const Eigen::Vector3d& origin,
                                       const Eigen::Vector3d& unit_dir,
                                       double max_distance) const = 0;
};

struct SyntheticScene {
  SceneFloor floor;
  std::optional<SceneWalls> walls;
  std::optional<SceneCeiling> ceiling;
  // Instance id of objects[i] is i + 1 (0 = no object).
  std::vector<SceneObject> objects;
  // Optional; shared so scenes stay cheap to copy. Its object k has instance id
  // objects.size() + 1 + k and class external->class_name(k). A ray takes the nearest of
  // the analytic and the external surfaces. Null: the analytic scene alone.
  std::shared_ptr<const ExternalGeometry> external;
};

// ---- Scanner and its output ----

// Ground truth per point. Never renumber (tests and tools store it).
enum class SurfaceKind : uint8_t { kNone = 0, kFloor = 1, kCeiling = 2, kWall = 3, kObject = 4 };

struct SyntheticScan {
  Scan scan;
  // Per cell, same indexing as scan.points; kNone and 0 where the cell has no valid point.
  std::vector<SurfaceKind> kind;
  std::vector<int32_t> instance;
  // World-frame unit normal of the true surface at the hit, facing the scanner (zero
  // where invalid): how steep the surface really is, for judging the floor labeller.
  std::vector<Eigen::Vector3f> normal;
  // instance_class[id] = class name of instance id; [0] is "".
  std::vector<std::string> instance_class;
};

// Pose of a scanner `height_m` above the floor at (x, y), facing `yaw`, tilted by
// `pitch` (REP-103: positive pitch turns the x axis down) and `roll`.
// The 64 beam elevations of a Velodyne HDL-64E S2, row 0 lowest, as its manual describes
// the two laser blocks (Velodyne, HDL-64E S2 User's Manual, 63-HDL64ES2 Rev. D, 2011):
// the lower block's 32 lasers from -24.33 deg to -8.83 deg, 1/2 deg apart, the upper
// block's 32 from -8.33 deg to +2.0 deg, 1/3 deg apart (the datasheet's "+2 to -24.8
// deg, about 0.4 deg" is the span of calibrated units; each unit's db.xml differs by a
// few hundredths of a degree per laser).
std::vector<Angle> Hdl64eElevations();

Pose ScannerPoseOnFloor(const SceneFloor& floor, const Eigen::Vector2d& xy, double height_m,
                        Angle yaw, Angle pitch = Angle(), Angle roll = Angle());

class SyntheticScanner {
 public:
  // How a grid cell maps to a ray in the scanner frame.
  enum class Geometry {
    // Column c at azimuth phi_c, row r at elevation e_r: columns are exactly the
    // constant-azimuth sweeps the floor labeller works on (the paper's re-sorted grid).
    kSweepGrid,
    // The physical 3DLS: the line scanner's fan (angle beta_c in its own plane) tilted
    // by e_r about the y axis; columns are cones, not planes, at large |beta|.
    kNoddingLine,
    // A spinning lidar: row r is beam r at elevation row_elevations[r] (rising), column c
    // the firing at azimuth -fov/2 + (c + 1/2) fov / points_per_line, so a full turn
    // repeats no column. What RingOrganizer makes of a real sweep with beam ids.
    kSpinningLidar,
    // A depth camera (structured light, time of flight): a pinhole with square pixels,
    // its focal length f = (points_per_line / 2) / tan(horizontal_fov / 2); column c
    // looks along (1, (c + 1/2 - W/2) / f, (r + 1/2 - H/2) / f) (row 0 lowest, column 0
    // rightmost), so the rows are lines of the image, not of constant elevation.
    // min_elevation / max_elevation and row_elevations are not used.
    kPinholeCamera,
  };

  struct Params {
    // Points per 2D line over horizontal_fov: 181, 361 or 721 (sec. 1.2). Columns.
    int points_per_line = 361;
    // Tilt steps over the elevation range: 250 or 500 (sec. 1.2). Rows.
    int lines = 500;
    // Horizontal field of view centred on x (180 deg, sec. 1.2). Column 0 is the most
    // negative azimuth (right, -y), azimuth rising with the column.
    Angle horizontal_fov = Degrees(180);
    // Elevation of row 0 and of the last row: 120 deg in total (sec. 1.2); the split
    // about the horizon is the mount's choice.
    Angle min_elevation = Degrees(-60);
    Angle max_elevation = Degrees(60);
    Geometry geometry = Geometry::kSweepGrid;
    // Gaussian range noise, 1 sigma: about the centimetre accuracy of the SICK LMS 200
    // the 3DLS is built on. 0 gives exact ranges.
    double range_noise_sigma_m = 0.01;
    // Returns beyond this are lost (LMS 200's long-range mode reaches about 80 m).
    double max_range_m = 80.0;
    // Probability that a return is lost at random (dark or specular surfaces).
    double dropout_probability = 0.0;
    // Noise sigma grows by this per metre of range (sigma = range_noise_sigma_m +
    // range_noise_per_m * range): weaker returns from afar are less precise. 0 keeps the
    // 3DLS's constant centimetre (sec. 1.2).
    double range_noise_per_m = 0.0;
    // Mixed pixels: a beam whose footprint straddles a depth edge returns a range between
    // the two surfaces. At a cell where, along its row or column, one neighbour lies more
    // than mixed_pixel_min_jump_m nearer or farther and over three times as far as the
    // opposite neighbour (an edge, not a grazing surface), the range moves toward that
    // neighbour's by a share drawn uniformly in [0, mixed_pixel_max_share]; 0.5 is a
    // footprint whose edge falls anywhere within it. 0 = off (the paper's clean edges).
    double mixed_pixel_max_share = 0.0;
    // Jumps below this are not edges (a few noise sigmas; a mix there changes nothing).
    double mixed_pixel_min_jump_m = 0.05;
    // Per-row elevations, rising (row 0 lowest), one per row: then `lines` must equal its
    // size and min_elevation/max_elevation are not used. Empty: `lines` rows evenly from
    // min_elevation to max_elevation (the 3DLS's tilt steps).
    std::vector<Angle> row_elevations;

    // A Velodyne HDL-64E S2 as on the KITTI car: kSpinningLidar, 64 beams of
    // Hdl64eElevations(), 2048 firings per turn (0.176 deg: the HDL-64E at 10 Hz gives
    // about 2080; KITTI's sweeps about 2000), 2 cm range sigma (datasheet: accuracy
    // < 2 cm), 120 m range (datasheet: 120 m on cars and foliage), no dropouts.
    static Params Hdl64e();

    // A Kinect-class depth camera: kPinholeCamera, 640 x 480, f = 525 px (horizontal
    // field of view 62.7 deg), 4.5 m range (Khoshelham and Elberink, Accuracy and
    // resolution of Kinect depth data, Sensors 2012: the recommended 1-3 m, data to about
    // 5 m), depth noise growing with range, 2 mm + 0.5 % of range (their random error rises
    // from a few mm at 1 m to about 4 cm at 5 m, quadratically; linear here, 2.7 cm at
    // 5 m), 2 % of the returns lost, mixed pixels at depth edges (up to half way).
    static Params DepthCamera();

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit SyntheticScanner(const Params& params);

  // Ray-casts `scene` from `scanner_pose` (world_from_scanner). Points are in the scanner
  // frame; scan.pose = scanner_pose. Same seed, same scan (std::mt19937_64).
  // Returns InvalidArgument for bad params, a degenerate scene (non-positive sizes, a
  // floor normal not facing up) or a scanner that is not above the floor; Internal when
  // scene.external returns a hit outside its contract.
  Result<SyntheticScan> Capture(const SyntheticScene& scene, const Pose& scanner_pose,
                                uint64_t seed) const;

  // Unit ray direction of cell (row, col) in the scanner frame.
  // REQUIRES: 0 <= row < lines, 0 <= col < points_per_line.
  Eigen::Vector3d RayDirection(int row, int col) const;

  const Params& params() const { return params_; }

 private:
  // Mixed pixels of Params (mixed_pixel_max_share > 0) applied to a captured scan.
  void MixEdgeRanges(const std::vector<double>& true_range, const std::vector<double>& unit_noise,
                     uint64_t seed, SyntheticScan& out) const;

  Params params_;
  std::vector<double> col_cos_, col_sin_, row_cos_, row_sin_;
};

}  // namespace silhouette
