// A range image rendered from a scan under one virtual view, with the map from each
// pixel back to the scan point it came from (needed for training labels and for the
// 3D position of detections).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace silhouette {

// Spherical projection of the view frame (x forward, y left, z up): column from
// azimuth (left of the image = largest azimuth, as seen by the sensor), row from
// elevation (top row = highest elevation).
struct SphericalProjection {
  double azimuth_max_rad = 0;    // azimuth of column 0's left edge
  double elevation_max_rad = 0;  // elevation of row 0's top edge
  double rad_per_px = 0;
  int width = 0;
  int height = 0;

  // Pixel coordinates (continuous) of a point in the view frame.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_view) const;
};

struct RangeImage {
  // Gray value from distance: near = bright (255), far = dark (1); 0 = no surface.
  cv::Mat1b gray;
  // Range in metres from the view origin; 0 where no surface.
  cv::Mat1f range_m;
  // Scan index (Scan::Index) of the point nearest each pixel's surface; -1 where none.
  cv::Mat1i point_index;
  SphericalProjection projection;
  // view_from_scanner used for this image.
  Eigen::Isometry3d view_from_scanner = Eigen::Isometry3d::Identity();
};

}  // namespace silhouette
