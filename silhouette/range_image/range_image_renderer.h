// Renders a labelled scan as a range image under a virtual view (Stiene 2006 sec. 1.2
// and 2): the scan grid is rasterised as a triangle mesh, gray values interpolated
// inside each triangle, but no triangle spans a range jump above a threshold, so
// every object standing apart from its background is enclosed by a black border.
// Floor and ceiling points are removed first. Immutable: Render() is thread-safe.
#pragma once

#include <Eigen/Geometry>

#include "silhouette/core/result.h"
#include "silhouette/range_image/range_image.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class RangeImageRenderer {
 public:
  struct Params {
    // Image resolution; with resolution_from_sensor, the least one. The paper renders
    // "at a resolution above the scan's"; 4 px per degree is 0.25 deg, about the
    // 3DLS's 0.5 deg x 0.24 deg at 361 x 500. Cost grows with its square.
    double pixels_per_degree = 4.0;
    // Follow the sensor: render at the grid's own angular resolution, one pixel per
    // cell's solid angle (the geometric mean of the median steps between horizontally
    // and vertically adjacent cells, sensor_resolution.h), times sensor_oversampling,
    // when that is finer than pixels_per_degree (at most max_pixels_per_degree). Ours:
    // a Kinect frame (~10 px/deg) would keep a sixth of its cells at 4 px/deg, a person
    // a few dozen pixels; a 3DLS-like scan (0.5 x 0.17-0.24 deg: ~3.4 px/deg) stays at
    // pixels_per_degree. The geometric mean rather than the finer step: the pixel count
    // follows the cell count, and an anisotropic grid is interpolated along its coarse
    // axis rather than multiplied along its fine one. false: exactly pixels_per_degree.
    bool resolution_from_sensor = true;
    // Pixels per cell side. 1: about one pixel per cell, as many as the grid has.
    double sensor_oversampling = 1.0;
    // Cap of the resolution taken from the sensor (0.05 deg): bounds time and memory for
    // very fine grids, beside the image size caps below.
    double max_pixels_per_degree = 20.0;
    // Largest range difference between two grid neighbours that is still bridged by a
    // triangle. Our value: people stand >= 0.3 m before walls, while neighbouring
    // points on one surface at 5 m differ by ~5 cm at 0.5 deg.
    double max_jump_m = 0.3;
    // ... plus this fraction of the nearer range, so grazing surfaces far away stay
    // connected. 0 = the paper's fixed threshold.
    double max_jump_fraction = 0.0;
    // A run of up to this many cells without a return, along a row or a column, whose
    // drawable neighbours on both sides agree within the jump threshold is a dropout
    // inside one surface (a dark or specular patch, a beam lost), not an edge: its
    // hole is covered from those neighbours. Ours: without it each lost return of a
    // 3DLS-like scan leaves a hole of about 2 x 2 px at 4 px/deg, which perforates thin
    // limbs and lets a person's outline leak into the wall behind it; a spinning
    // lidar's ring grid has single empty columns where a ring fired fewer times than
    // the grid has columns. 0: missing returns leave holes (the paper's mesh).
    int max_dropout_cells = 2;
    // Flying pixels (mixed pixels): where a beam straddles an object's edge, the sensor
    // returns a range between the object and what lies behind it, joined by the jump
    // rule to neither, so the object's outermost cells fall out of the mesh and a thin
    // or distant object (a person side-on at 6 m is 4 cells of a 3DLS wide) breaks into
    // specks. A drawable cell whose range lies between those of its two row (or column)
    // neighbours, joined to neither, is drawn at the nearer neighbour's range, along its
    // own ray: the object covered part of the beam, so its edge lies within the cell.
    // Ours. false: every return is drawn where it was measured.
    bool snap_flying_pixels = true;
    // Ranges mapped to gray 255 (nearest) .. 1 (farthest); beyond: not drawn.
    double min_range_m = 0.0;
    double max_range_m = 20.0;
    // The image covers the angular extent of the valid points, capped to this.
    double max_fov_horizontal_deg = 360.0;
    double max_fov_vertical_deg = 180.0;
    // Image size cap, protecting memory against absurd extents.
    int max_width_px = 4096;
    int max_height_px = 2048;
    // Remove labelled floor / ceiling points before rendering (paper sec. 2), and wall
    // points (ours, wall_labeller.h) like them.
    bool remove_floor = true;
    bool remove_ceiling = true;
    bool remove_walls = true;
    // Whether points labelled `l` are removed before rendering.
    bool Removes(PointLabel l) const {
      return (remove_floor && l == PointLabel::kFloor) ||
             (remove_ceiling && l == PointLabel::kCeiling) ||
             (remove_walls && l == PointLabel::kWall);
    }
    Status Validate() const;
  };

  explicit RangeImageRenderer(const Params& params) : params_(params) {}

  // `labels` may be empty (then nothing is removed); otherwise it must match the scan.
  // `view_from_scanner` moves the virtual camera: identity is the scanner's own view.
  // Returns InvalidArgument for a bad scan/labels, FailedPrecondition when no point is
  // left to draw.
  Result<RangeImage> Render(
      const Scan& scan, const LabelGrid& labels,
      const Eigen::Isometry3d& view_from_scanner = Eigen::Isometry3d::Identity()) const;

  // The resolution Render() uses for `scan` (the same for every view): pixels_per_degree,
  // or with resolution_from_sensor the sensor's, clamped to [pixels_per_degree,
  // max_pixels_per_degree]; pixels_per_degree when the grid has too few adjacent valid
  // cells to tell. REQUIRES: valid Params.
  double PixelsPerDegree(const Scan& scan) const;

 private:
  Params params_;
};

}  // namespace silhouette
