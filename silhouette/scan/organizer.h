// Turns a point list into the organized grid the pipeline needs, and fixes the row
// order of grids that arrive upside down (camera-style clouds store the top row first).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class ScanOrganizer {
 public:
  struct Params {
    // Grid columns over the azimuth range of the points. 0: chosen from the data so
    // that a cell holds about one point (sqrt of the point count, scaled by the
    // aspect of the angular extent).
    int columns = 0;
    // Grid rows over the elevation range. 0: chosen from the data as above.
    int rows = 0;
    Status Validate() const;
  };

  explicit ScanOrganizer(const Params& params) : params_(params) {}

  // Bins points by azimuth (atan2(y, x)) and elevation (atan2(z, hypot(x, y))) into a
  // grid with rising elevation by row; where several points fall in one cell the
  // nearest is kept (it occludes the others). NaN points are dropped.
  // Returns InvalidArgument when no point is finite.
  Result<Scan> Organize(const std::vector<Eigen::Vector3f>& points) const;

 private:
  Params params_;
};

// Flips the rows of an organized scan in place when its mean elevation falls with the
// row index, so that row 0 is the lowest, as Scan requires.
void OrientRowsUpward(Scan& scan);

}  // namespace silhouette
