#include "silhouette/floor/cloud_floor_labeller.h"

#include <algorithm>
#include <limits>
#include <string>

namespace silhouette {

Status CloudFloorLabeller::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(organizer.Validate());
  SILHOUETTE_RETURN_IF_ERROR(labeller.Validate());
  if (spare_columns < 0) {
    return Status::InvalidArgument("CloudFloorLabeller.Params.spare_columns: must be >= 0, got " +
                                   std::to_string(spare_columns));
  }
  return Status::Ok();
}

CloudFloorLabeller::Params CloudFloorLabeller::Params::KittiHdl64() {
  Params p;
  p.labeller = FloorLabeller::Params::KittiHdl64();
  return p;
}

Result<std::vector<PointLabel>> CloudFloorLabeller::Label(
    const std::vector<Eigen::Vector3f>& points, const Pose& pose) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  std::vector<int> cell_of;
  SILHOUETTE_ASSIGN_OR_RETURN(Scan scan,
                              ScanOrganizer(params_.organizer).Organize(points, &cell_of));
  scan.pose = pose;
  SILHOUETTE_ASSIGN_OR_RETURN(LabelGrid grid, FloorLabeller(params_.labeller).Label(scan));

  std::vector<PointLabel> labels(points.size(), PointLabel::kInvalid);
  // Raw pointers: stores through them cannot alias the vectors' own fields.
  PointLabel* out = labels.data();
  const int* cells = cell_of.data();
  const Eigen::Vector3f* in = points.data();
  const Eigen::Vector3f* kept = scan.points.data();
  const PointLabel* grid_labels = grid.data();
  std::vector<int> lost;  // points whose cell holds a nearer one
  for (size_t i = 0; i < points.size(); ++i) {
    const int cell = cells[i];
    if (cell < 0) continue;
    const Eigen::Vector3f &p = in[i], &q = kept[cell];
    if (q.x() == p.x() && q.y() == p.y() && q.z() == p.z()) {
      out[i] = grid_labels[cell];
    } else {
      lost.push_back(static_cast<int>(i));
    }
  }
  // A lost point takes the label of the nearest point of its row.
  const int width = scan.width;
  for (int i : lost) {
    const int cell = cells[i];
    const int row_start = cell / width * width;
    const int first = std::max(cell - params_.spare_columns, row_start);
    const int last = std::min(cell + params_.spare_columns, row_start + width - 1);
    const Eigen::Vector3f& p = in[i];
    float best = std::numeric_limits<float>::infinity();
    int nearest = -1;
    for (int c = first; c <= last; ++c) {
      // Invalid cells hold NaN: their distance compares false.
      const float dx = kept[c].x() - p.x(), dy = kept[c].y() - p.y(), dz = kept[c].z() - p.z();
      const float d2 = dx * dx + dy * dy + dz * dz;
      const bool closer = d2 < best;
      best = closer ? d2 : best;
      nearest = closer ? c : nearest;
    }
    if (nearest >= 0) out[i] = grid_labels[nearest];
  }
  return labels;
}

}  // namespace silhouette
