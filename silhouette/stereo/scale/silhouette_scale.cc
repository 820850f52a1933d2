#include "silhouette/stereo/scale/silhouette_scale.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/core/statistics.h"
#include "silhouette/stereo/scale/object_scale.h"

namespace silhouette {
namespace {

Status FieldError(const char* field, const std::string& rule, double got) {
  std::ostringstream s;
  s << "silhouette_scale." << field << ": " << rule << ", got " << got;
  return Status::InvalidArgument(s.str());
}

// The first and last nonzero column of `row` (n pixels); false when there is none.
bool RowExtent(const uint8_t* row, int n, int* first, int* last) {
  int a = 0;
  while (a < n && row[a] == 0) ++a;
  if (a == n) return false;
  int b = n - 1;
  while (row[b] == 0) --b;
  *first = a;
  *last = b;
  return true;
}

// One edge of the silhouette on one row: its left-image column and its disparity.
struct RowEdge {
  double row = 0;
  double column = 0;
  double disparity = 0;
};

// Median of each edge's disparities over `window` neighbouring entries (rows the
// object spans, in order); the ends use the entries there are.
void MedianAlongRows(std::vector<RowEdge>* edges, int window) {
  if (window <= 1 || edges->size() < 3) return;
  const int half = window / 2, n = static_cast<int>(edges->size());
  std::vector<double> raw(n);
  for (int i = 0; i < n; ++i) raw[i] = (*edges)[i].disparity;
  std::vector<double> w;
  for (int i = 0; i < n; ++i) {
    w.assign(raw.begin() + std::max(0, i - half), raw.begin() + std::min(n, i + half + 1));
    (*edges)[i].disparity = Median(w);
  }
}

// Pixels per row of `mask`.
std::vector<int> RowProfile(const cv::Mat& mask) {
  std::vector<int> out(mask.rows);
  for (int y = 0; y < mask.rows; ++y) out[y] = cv::countNonZero(mask.row(y));
  return out;
}

// The shift s in [-search, search] minimising sum_y |left[y] - right[y + s]| over the
// rows either profile holds (normalised by the pixels compared), ties to the smaller |s|.
int BestRowOffset(const std::vector<int>& left, const std::vector<int>& right, int search) {
  const int n = static_cast<int>(left.size());
  double best = INFINITY;
  int best_shift = 0;
  for (int k = 0; k <= 2 * search; ++k) {
    const int s = (k % 2 == 1 ? 1 : -1) * ((k + 1) / 2);  // 0, 1, -1, 2, -2, ...
    double diff = 0, mass = 0;
    for (int y = 0; y < n; ++y) {
      const int r = (y + s >= 0 && y + s < n) ? right[y + s] : 0;
      diff += std::abs(left[y] - r);
      mass += left[y] + r;
    }
    const double cost = mass > 0 ? diff / mass : 0;
    if (cost < best) {
      best = cost;
      best_shift = s;
    }
  }
  return best_shift;
}

}  // namespace

Status SilhouetteScale::Params::Validate() const {
  if (max_rows < 2) return FieldError("max_rows", "must be >= 2", max_rows);
  if (median_rows < 1 || median_rows % 2 == 0) {
    return FieldError("median_rows", "must be odd and >= 1", median_rows);
  }
  if (!(std::isfinite(min_disparity_px) && min_disparity_px > 0)) {
    return FieldError("min_disparity_px", "must be finite and > 0", min_disparity_px);
  }
  if (!(std::isfinite(max_disparity_px) && max_disparity_px >= min_disparity_px)) {
    return FieldError("max_disparity_px", "must be finite and >= min_disparity_px",
                      max_disparity_px);
  }
  if (!(std::isfinite(max_depth_from_median_m) && max_depth_from_median_m >= 0)) {
    return FieldError("max_depth_from_median_m", "must be finite and >= 0 (0: off)",
                      max_depth_from_median_m);
  }
  if (min_rows < 2) return FieldError("min_rows", "must be >= 2", min_rows);
  if (row_offset_search_px < 0) {
    return FieldError("row_offset_search_px", "must be >= 0", row_offset_search_px);
  }
  if (max_row_offset_px < 0)
    return FieldError("max_row_offset_px", "must be >= 0", max_row_offset_px);
  return Status::Ok();
}

bool IsUnrectifiedRefusal(const Status& status) {
  return status.code() == StatusCode::kFailedPrecondition &&
         status.message().find("unrectified") != std::string::npos;
}

Result<SilhouetteScaleMeasurement> SilhouetteScale::Measure(const cv::Mat& left_mask,
                                                            const cv::Mat& right_mask,
                                                            const StereoCalibration& calibration,
                                                            bool known_rectified) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(calibration.Validate());
  if (left_mask.empty() || left_mask.type() != CV_8UC1) {
    return Status::InvalidArgument("left_mask: must be a non-empty CV_8UC1 mask");
  }
  if (right_mask.size() != left_mask.size() || right_mask.type() != CV_8UC1) {
    return Status::InvalidArgument("right_mask: must be a CV_8UC1 mask of the left's size");
  }
  SilhouetteScaleMeasurement out;
  const std::vector<int> left_profile = RowProfile(left_mask),
                         right_profile = RowProfile(right_mask);
  out.row_offset_px = BestRowOffset(left_profile, right_profile, params_.row_offset_search_px);
  if (!known_rectified && std::abs(out.row_offset_px) > params_.max_row_offset_px) {
    return Status::FailedPrecondition(
        "the stereo pair looks unrectified (rectify both images with the calibration first): the "
        "object's silhouette lines up best " +
        std::to_string(std::abs(out.row_offset_px)) + " px " +
        (out.row_offset_px > 0 ? "lower" : "higher") + " in the right image (at most " +
        std::to_string(params_.max_row_offset_px) + " px on a rectified pair)");
  }
  // Rows holding the object in both views.
  std::vector<int> rows;
  for (int y = 0; y < left_mask.rows; ++y) {
    if (left_profile[y] > 0 && right_profile[y] > 0) rows.push_back(y);
  }
  // Evenly spread rows, at most max_rows, keeping the first and the last.
  std::vector<int> used;
  if (static_cast<int>(rows.size()) <= params_.max_rows) {
    used = rows;
  } else {
    for (int k = 0; k < params_.max_rows; ++k) {
      used.push_back(rows[static_cast<size_t>(k) * (rows.size() - 1) / (params_.max_rows - 1)]);
    }
  }
  std::vector<RowEdge> left_edges, right_edges;
  for (int y : used) {
    int l0 = 0, l1 = 0, r0 = 0, r1 = 0;  // every used row holds both (rows above)
    RowExtent(left_mask.ptr<uint8_t>(y), left_mask.cols, &l0, &l1);
    RowExtent(right_mask.ptr<uint8_t>(y), right_mask.cols, &r0, &r1);
    auto in_range = [&](double d) {
      return d >= params_.min_disparity_px && d <= params_.max_disparity_px;
    };
    // The outline runs along the pixels' outer sides: half a pixel beyond the first and
    // last pixel centres (else every object comes out one pixel small each way).
    const double v = y == rows.front() ? y - 0.5 : y == rows.back() ? y + 0.5 : y;
    if (in_range(l0 - r0)) left_edges.push_back({v, l0 - 0.5, double(l0 - r0)});
    if (in_range(l1 - r1)) right_edges.push_back({v, l1 + 0.5, double(l1 - r1)});
  }
  out.rows = static_cast<int>(rows.size());
  const int edge_rows = static_cast<int>(std::max(left_edges.size(), right_edges.size()));
  if (edge_rows < params_.min_rows) {
    return Status::FailedPrecondition(
        "too few rows with the object in both views at a disparity in [" +
        std::to_string(params_.min_disparity_px) + ", " + std::to_string(params_.max_disparity_px) +
        "] px: " + std::to_string(edge_rows) + " (need " + std::to_string(params_.min_rows) + ")");
  }
  MedianAlongRows(&left_edges, params_.median_rows);
  MedianAlongRows(&right_edges, params_.median_rows);

  std::vector<Eigen::Vector3d> points;
  std::vector<double> depths;
  for (const std::vector<RowEdge>* edges : {&left_edges, &right_edges}) {
    for (const RowEdge& e : *edges) {
      SILHOUETTE_ASSIGN_OR_RETURN(
          const Eigen::Vector3d p,
          calibration.Triangulate({e.column, e.row}, {e.column - e.disparity, e.row}));
      points.push_back(p);
      depths.push_back(p.z());
    }
  }
  out.median_depth_m = Median(depths);
  if (params_.max_depth_from_median_m > 0) {
    std::vector<Eigen::Vector3d> kept;
    for (const Eigen::Vector3d& p : points) {
      if (std::abs(p.z() - out.median_depth_m) <= params_.max_depth_from_median_m) {
        kept.push_back(p);
      }
    }
    points.swap(kept);
  }
  if (points.size() < 2) {
    return Status::FailedPrecondition("fewer than 2 silhouette edge points within " +
                                      std::to_string(params_.max_depth_from_median_m) +
                                      " m of the median depth");
  }
  out.edges_used = static_cast<int>(points.size());
  const FarthestPairResult far = FarthestPair(points);
  out.scale_m = far.distance;
  out.first = points[far.first];
  out.second = points[far.second];
  return out;
}

}  // namespace silhouette
