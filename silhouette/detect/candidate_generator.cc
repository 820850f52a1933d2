#include "silhouette/detect/candidate_generator.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <string>

namespace silhouette {
namespace {

struct Box3 {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY);
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(-INFINITY);
  void Add(const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void Add(const Box3& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  double LargestSide() const {
    return (hi.array() >= lo.array()).all() ? static_cast<double>((hi - lo).maxCoeff()) : 0.0;
  }
};

// Paints each contour's filled region with its index, largest first, so a region lying
// inside another (seen through its gap) keeps its own index.
cv::Mat1i PaintRegions(const std::vector<Contour>& contours, cv::Size size) {
  cv::Mat1i region(size, -1);
  std::vector<int> order(contours.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return contours[a].area_px > contours[b].area_px;
  });
  for (int i : order) {
    const std::vector<std::vector<cv::Point>> one = {contours[i].points};
    cv::drawContours(region, one, 0, cv::Scalar(i), cv::FILLED);
  }
  return region;
}

const Eigen::Vector3f* PointAt(const Scan& scan, const RangeImage& image, int r, int c) {
  const int index = image.point_index(r, c);
  if (index < 0 || index >= scan.size() || !scan.IsValid(index)) return nullptr;
  return &scan.points[index];
}

// The smallest 3D distance between points of two regions within `reach` px of each
// other, for every pair of regions that come that close. Only border pixels of a
// region (a 4-neighbour in another region or none) search their window.
std::map<std::pair<int, int>, double> NeighbourGaps(const Scan& scan, const RangeImage& image,
                                                    const cv::Mat1i& region, int reach) {
  std::map<std::pair<int, int>, double> gaps;
  const int rows = region.rows, cols = region.cols;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int a = region(r, c);
      if (a < 0) continue;
      const bool border = (r == 0 || region(r - 1, c) != a) || (r + 1 == rows || region(r + 1, c) != a) ||
                          (c == 0 || region(r, c - 1) != a) || (c + 1 == cols || region(r, c + 1) != a);
      if (!border) continue;
      const Eigen::Vector3f* p = PointAt(scan, image, r, c);
      if (p == nullptr) continue;
      for (int y = std::max(0, r - reach); y <= std::min(rows - 1, r + reach); ++y) {
        for (int x = std::max(0, c - reach); x <= std::min(cols - 1, c + reach); ++x) {
          const int b = region(y, x);
          if (b <= a) continue;  // each pair once, from its lower index
          const Eigen::Vector3f* q = PointAt(scan, image, y, x);
          if (q == nullptr) continue;
          const double d = static_cast<double>((*p - *q).norm());
          auto [it, inserted] = gaps.emplace(std::make_pair(a, b), d);
          if (!inserted) it->second = std::min(it->second, d);
        }
      }
    }
  }
  return gaps;
}

std::vector<Box3> RegionBoxes(const Scan& scan, const RangeImage& image, const cv::Mat1i& region,
                              size_t count) {
  std::vector<Box3> boxes(count);
  for (int r = 0; r < region.rows; ++r) {
    for (int c = 0; c < region.cols; ++c) {
      const int a = region(r, c);
      if (a < 0) continue;
      if (const Eigen::Vector3f* p = PointAt(scan, image, r, c)) boxes[a].Add(*p);
    }
  }
  return boxes;
}

// The outline of the parts and of the gaps between neighbouring parts (pixels within
// `reach` of both), or nullopt when that is not one region.
std::optional<Contour> UnionOutline(const std::vector<Contour>& contours, const cv::Mat1i& region,
                                    const std::vector<int>& parts,
                                    const std::set<std::pair<int, int>>& joined, int reach) {
  cv::Rect roi;
  for (int p : parts) roi = roi.empty() ? contours[p].bbox : (roi | contours[p].bbox);
  roi.x -= reach + 1;
  roi.y -= reach + 1;
  roi.width += 2 * (reach + 1);
  roi.height += 2 * (reach + 1);
  roi &= cv::Rect(0, 0, region.cols, region.rows);
  const cv::Mat1i labels = region(roi);
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * reach + 1, 2 * reach + 1));
  std::vector<cv::Mat1b> grown(parts.size());
  cv::Mat1b mask = cv::Mat1b::zeros(roi.size());
  for (size_t k = 0; k < parts.size(); ++k) {
    const cv::Mat1b own = labels == parts[k];
    mask |= own;
    cv::dilate(own, grown[k], kernel);
  }
  for (size_t i = 0; i < parts.size(); ++i) {
    for (size_t j = i + 1; j < parts.size(); ++j) {
      if (joined.count({parts[i], parts[j]}) == 0) continue;
      mask |= grown[i] & grown[j];
    }
  }
  std::vector<std::vector<cv::Point>> borders;
  cv::findContours(mask, borders, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, roi.tl());
  if (borders.size() != 1) return std::nullopt;
  Contour out;
  out.points = std::move(borders.front());
  out.area_px = cv::contourArea(out.points);
  out.bbox = cv::boundingRect(out.points);
  return out;
}

}  // namespace

Status CandidateGenerator::Params::Validate() const {
  std::ostringstream s;
  if (neighbour_px < 1 || neighbour_px > 32) {
    s << "neighbour_px: must be in [1, 32], got " << neighbour_px;
  } else if (!(std::isfinite(reference_pixels_per_degree) && reference_pixels_per_degree > 0)) {
    s << "reference_pixels_per_degree: must be finite and > 0, got "
      << reference_pixels_per_degree;
  } else if (!(std::isfinite(max_gap_m) && max_gap_m >= 0)) {
    s << "max_gap_m: must be finite and >= 0, got " << max_gap_m;
  } else if (max_parts < 2 || max_parts > 8) {
    s << "max_parts: must be in [2, 8], got " << max_parts;
  } else if (max_unions < 0) {
    s << "max_unions: must be >= 0, got " << max_unions;
  } else if (!(std::isfinite(max_union_size_m) && max_union_size_m > 0)) {
    s << "max_union_size_m: must be finite and > 0, got " << max_union_size_m;
  }
  return s.str().empty() ? Status::Ok() : Status::InvalidArgument(s.str());
}

Result<ViewCandidates> CandidateGenerator::Generate(const Scan& scan,
                                                    const ViewSegmentation& view) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  const RangeImage& image = view.image;
  if (image.point_index.empty()) return Status::InvalidArgument("view.image: empty");
  ViewCandidates out;
  out.region_of_pixel = PaintRegions(view.contours, image.point_index.size());
  for (size_t i = 0; i < view.contours.size(); ++i) {
    out.candidates.push_back({view.contours[i], {static_cast<int>(i)}});
  }
  if (!params_.unions || view.contours.size() < 2 || params_.max_unions == 0) return out;

  // The reach in this image's pixels (its projection's resolution; a hand-made image
  // without one keeps neighbour_px).
  int reach = params_.neighbour_px;
  if (image.projection.rad_per_px > 0) {
    const double px_per_degree = (std::numbers::pi / 180.0) / image.projection.rad_per_px;
    reach = std::clamp(static_cast<int>(std::lround(params_.neighbour_px * px_per_degree /
                                                    params_.reference_pixels_per_degree)),
                       1, 32);
  }
  const std::map<std::pair<int, int>, double> gaps =
      NeighbourGaps(scan, image, out.region_of_pixel, reach);
  std::set<std::pair<int, int>> joined;
  std::vector<std::vector<int>> neighbours(view.contours.size());
  for (const auto& [pair, gap] : gaps) {
    if (gap > params_.max_gap_m) continue;
    joined.insert(pair);
    neighbours[pair.first].push_back(pair.second);
    neighbours[pair.second].push_back(pair.first);
  }
  if (joined.empty()) return out;
  const std::vector<Box3> boxes =
      RegionBoxes(scan, image, out.region_of_pixel, view.contours.size());

  // Connected part sets, grown one neighbour at a time, smallest first.
  std::set<std::vector<int>> seen;
  std::vector<std::vector<int>> layer;
  for (const auto& pair : joined) layer.push_back({pair.first, pair.second});
  int unions = 0;
  for (int size = 2; size <= params_.max_parts && !layer.empty(); ++size) {
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& parts : layer) {
      if (unions >= params_.max_unions) break;
      if (!seen.insert(parts).second) continue;
      Box3 box;
      for (int p : parts) box.Add(boxes[p]);
      if (box.LargestSide() > params_.max_union_size_m) continue;  // only grows
      std::optional<Contour> outline =
          UnionOutline(view.contours, out.region_of_pixel, parts, joined, reach);
      if (!outline) continue;
      out.candidates.push_back({std::move(*outline), parts});
      ++unions;
      if (size == params_.max_parts) continue;
      for (int p : parts) {
        for (int q : neighbours[p]) {
          if (std::binary_search(parts.begin(), parts.end(), q)) continue;
          std::vector<int> grown = parts;
          grown.insert(std::upper_bound(grown.begin(), grown.end(), q), q);
          if (seen.count(grown) == 0) next.push_back(std::move(grown));
        }
      }
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    layer = std::move(next);
  }
  return out;
}

PointsSummary SummarisePartPoints(const Scan& scan, const RangeImage& image,
                                  const cv::Mat1i& region_of_pixel, const Candidate& candidate) {
  const std::vector<int>& parts = candidate.parts;
  const cv::Rect box =
      candidate.contour.bbox & cv::Rect(0, 0, region_of_pixel.cols, region_of_pixel.rows);
  PointsSummary out;
  std::vector<uint8_t> seen(static_cast<size_t>(std::max(0, scan.size())), 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int r = box.y; r < box.y + box.height; ++r) {
    const int* region = region_of_pixel[r];
    for (int c = box.x; c < box.x + box.width; ++c) {
      if (region[c] < 0 || !std::binary_search(parts.begin(), parts.end(), region[c])) continue;
      const int index = image.point_index(r, c);
      if (index < 0 || index >= scan.size() || seen[index] || !scan.IsValid(index)) continue;
      seen[index] = 1;
      const Eigen::Vector3d p = scan.points[index].cast<double>();
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++out.num_points;
    }
  }
  if (out.num_points == 0) return out;
  out.centroid_m = sum / out.num_points;
  out.extent_m = hi - lo;
  return out;
}

}  // namespace silhouette
