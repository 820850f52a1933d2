// Finds the plane the objects of a scan stand on (the floor, or a table top seen
// obliquely) from the points alone, for sensors that give no gravity: depth cameras and
// hand-held scanners whose scan pose is identity. Levelling the scan by its normal lets
// the slope rule of FloorLabeller (Stiene 2006 sec. 2, which assumes a level scanner as
// on the paper's robot) call that plane floor and what stands on it object. Ours: the
// paper's scanner always knows its pose.
//
// Method: RANSAC (Fischler & Bolles 1981) on a random sample of the valid points, a
// hypothesis kept only when its normal lies within max_tilt of the up axis (the
// scanner's z axis unless another is given) and the scanner is at least
// min_sensor_height_m above it; the best plane's inliers are set aside and the search
// repeated for up to max_planes planes; a plane with much of the scan beneath it is
// dropped (max_below_fraction). Of the planes with at least low_preference of the
// largest one's support, the one lowest in the scanner's view
// (mean elevation of its inliers) wins, so a wall that a steeply pitched camera sees at
// the same tilt as the floor loses to the floor. It is then refitted by least squares
// (Eigen's self-adjoint eigensolver) to all scan points near it.
// Immutable after construction: Find() may run on many threads at once.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// A plane n . p + offset = 0 in the scanner frame, n unit and pointing to the scanner's
// side (offset > 0 is the scanner's height above it).
struct SupportPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  int inliers = 0;      // scan points within Params::inlier_distance_m of it
  double tilt_rad = 0;  // angle between the normal and the `up` it was searched around
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  // The smallest rotation taking the normal to +z: a levelled frame in which the plane is
  // horizontal (yaw is arbitrary, and irrelevant to the floor labeller).
  Eigen::Quaterniond LevelledFromScanner() const;
};

class SupportPlaneFinder {
 public:
  struct Params {
    // Valid points drawn (fixed seed) for the RANSAC search. Ours: a plane covering a
    // tenth of the scan then has ~150 sample points, ample for a hypothesis count that
    // separates it from noise; the cost is linear in it (4000 cost 2.4 ms a scan, a
    // sixth of a whole recognition).
    int sample_points = 1500;
    // Hypotheses (three sample points each) per plane searched. Ours: no hypothesis
    // falls wholly on a plane holding 20 % of the remaining sample with chance
    // (1 - 0.2^3)^300 ~ 0.09, on one holding 30 % with chance ~ 3e-4.
    int iterations = 300;
    // Largest distance of an inlier from the plane. Ours: three times the 1 cm range
    // noise of a laser scanner, and a Kinect's depth error at about 2 m.
    double inlier_distance_m = 0.03;
    // Largest angle between a candidate's normal and the scanner's up axis (+z). Ours:
    // covers a depth camera looking down at 45 deg onto a table (PCL's table scene: 33
    // deg), excludes the walls of a scanner pitched by up to 40 deg (PCL's person.pcd:
    // the wall behind at 60 deg) and, by the orientation towards the scanner, every
    // ceiling and every table top above the scanner.
    Angle max_tilt = Degrees(50);
    // The scanner must be at least this high above a candidate. Ours: excludes planes
    // through the scanner (a surface it is held against) and ledges at its own height.
    double min_sensor_height_m = 0.1;
    // A candidate needs at least this fraction of the sample as inliers. Ours: the floors
    // of the 3DLS-like scans hold 20-45 %, PCL's table top 60 %; smaller planes are
    // often not horizontal (in PCL's person.pcd a 12 % plane tilted 28 deg, whose
    // levelling cut the person's shoulders away), and a wrong levelling costs more
    // than none.
    double min_support_fraction = 0.15;
    // A support plane has most of the scan on or above it: a candidate with more than
    // this fraction of the sample farther than inlier_distance_m below it is not one (a
    // wall, or the chest of a person close to a depth camera: 62 % of PCL's person.pcd
    // lies behind it). Ours: the floor seen past a table top's edge is a third of PCL's
    // table scene; a floor has next to nothing below it.
    double max_below_fraction = 0.5;
    // Planes searched one after another (each without the previous ones' inliers).
    int max_planes = 3;
    // Planes with at least this fraction of the largest one's support compete on being
    // lowest in the view; smaller ones are ignored. Ours: the floor seen past a large
    // table top is usually smaller than it.
    double low_preference = 0.3;
    // Least-squares refits on the scan points within inlier_distance_m (of at most
    // refit_points), each refit collecting the inliers afresh.
    int refits = 2;
    // Points the refits use at most, every k-th valid point (the final inlier count
    // takes them all): 20,000 points fix a plane's normal to hundredths of a degree at a
    // ninth of a 361 x 500 scan's cost.
    int refit_points = 20000;
    uint64_t seed = 1;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit SupportPlaneFinder(const Params& params) : params_(params) {}

  // The support plane of `scan` (points in its own frame; the pose is not used), its
  // normal within max_tilt of `up` (scanner frame; the scanner's z axis by default).
  // NotFound when no plane satisfies the Params (e.g. a scan of a wall only);
  // InvalidArgument for bad Params, a non-finite or zero `up`, or a scan that fails
  // Scan::Validate().
  Result<SupportPlane> Find(const Scan& scan,
                            const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) const;

 private:
  Params params_;
};

// Turns floor labels of points more than `max_height_m` + `grade` x (their distance from
// the scanner along the plane) above `plane` into object: the slope rule calls the
// lowest part of a wall or object floor when its neighbour below lies metres nearer on
// the floor (far out, a sweep's points are far apart), which a known support plane
// exposes; the grade lets ground that rises slowly away from the scanner stay floor.
// Labels other than floor are left. REQUIRES: labels of `scan` (same size) and a Scan
// that passes Validate().
void RejectFloorAboveSupport(const Scan& scan, const SupportPlane& plane, double max_height_m,
                             double grade, LabelGrid& labels);

// True when the scan carries no pose: position zero and orientation identity (within
// 1e-9, as ConvertOpticalToRep103 reads PCD's default VIEWPOINT). Such a scan may have
// any tilt, and its gravity must come from the points.
bool HasNoPose(const Scan& scan);

}  // namespace silhouette
