#include "silhouette/contours/contour_augmentation.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace silhouette {
namespace {

// The largest outer border of `mask` (whose pixel (0, 0) is `origin`), if any.
std::optional<Contour> LargestBorder(const cv::Mat1b& mask, cv::Point origin) {
  std::vector<std::vector<cv::Point>> borders;
  cv::findContours(mask, borders, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, origin);
  if (borders.empty()) return std::nullopt;
  size_t best = 0;
  double best_area = -1;
  for (size_t i = 0; i < borders.size(); ++i) {
    const double area = cv::contourArea(borders[i]);
    if (area > best_area) best = i, best_area = area;
  }
  Contour out;
  out.points = std::move(borders[best]);
  out.area_px = best_area;
  out.bbox = cv::boundingRect(out.points);
  return out;
}

}  // namespace

Status ContourAugmentationParams::Validate() const {
  const auto fraction_ok = [](double f) { return std::isfinite(f) && f > 0 && f < 1; };
  std::ostringstream s;
  for (double f : cuts_from_below) {
    if (!fraction_ok(f)) s << "cuts_from_below: fractions must be in (0, 1), got " << f;
  }
  for (double f : cuts_from_above) {
    if (!fraction_ok(f) && s.str().empty()) {
      s << "cuts_from_above: fractions must be in (0, 1), got " << f;
    }
  }
  if (s.str().empty() && !(std::isfinite(min_area_fraction) && min_area_fraction >= 0 &&
                           min_area_fraction <= 1)) {
    s << "min_area_fraction: must be in [0, 1], got " << min_area_fraction;
  }
  return s.str().empty() ? Status::Ok() : Status::InvalidArgument(s.str());
}

Result<std::vector<Contour>> AugmentContour(const Contour& contour,
                                            const ContourAugmentationParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  std::vector<Contour> out;
  if (!params.enabled || contour.points.size() < 3) return out;
  const cv::Rect box = cv::boundingRect(contour.points);
  if (box.width < 2 || box.height < 2) return out;
  // The filled outline in its own box, one pixel of margin for the border follower.
  const cv::Point origin = box.tl() - cv::Point(1, 1);
  cv::Mat1b filled = cv::Mat1b::zeros(box.height + 2, box.width + 2);
  const std::vector<std::vector<cv::Point>> one = {contour.points};
  cv::drawContours(filled, one, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(),
                   INT_MAX, -origin);
  const double area = std::max(1.0, static_cast<double>(cv::countNonZero(filled)));
  const auto keep = [&](const cv::Mat1b& mask) {
    if (cv::countNonZero(mask) < params.min_area_fraction * area) return;
    if (std::optional<Contour> c = LargestBorder(mask, origin)) out.push_back(std::move(*c));
  };
  if (params.mirror) {
    cv::Mat1b mirrored;
    cv::flip(filled, mirrored, 1);  // about the box's vertical axis: same box
    keep(mirrored);
  }
  // Image rows grow downwards: "below" is the bottom rows of the box.
  const int top = 1, bottom = box.height + 1;  // rows of the object in `filled`
  for (double f : params.cuts_from_below) {
    cv::Mat1b cut = filled.clone();
    const int from = bottom - static_cast<int>(std::lround(f * box.height));
    cut.rowRange(std::clamp(from, top, bottom), cut.rows).setTo(0);
    keep(cut);
  }
  for (double f : params.cuts_from_above) {
    cv::Mat1b cut = filled.clone();
    const int to = top + static_cast<int>(std::lround(f * box.height));
    cut.rowRange(0, std::clamp(to, top, bottom)).setTo(0);
    keep(cut);
  }
  return out;
}

}  // namespace silhouette
