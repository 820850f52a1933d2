#include "silhouette/stereo/depth/region_relief.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "silhouette/core/statistics.h"

namespace silhouette {

Status RegionReliefParams::Validate() const {
  if (inside_px < 1 || inside_px > 16) return Status::InvalidArgument("inside_px: in [1, 16]");
  if (gap_px < 0 || gap_px > 16) return Status::InvalidArgument("gap_px: in [0, 16]");
  if (ring_px < 1 || ring_px > 32) return Status::InvalidArgument("ring_px: in [1, 32]");
  if (sample_step_px < 1) return Status::InvalidArgument("sample_step_px: must be >= 1");
  if (max_points < 1) return Status::InvalidArgument("max_points: must be >= 1");
  if (window_px < 1 || window_px > 64) return Status::InvalidArgument("window_px: in [1, 64]");
  if (!(step_px > 0) || !std::isfinite(step_px)) {
    return Status::InvalidArgument("step_px: must be positive");
  }
  if (min_points < 1) return Status::InvalidArgument("min_points: must be >= 1");
  if (!(min_relative_gap > 0) || !std::isfinite(min_relative_gap)) {
    return Status::InvalidArgument("min_relative_gap: must be positive");
  }
  if (!(min_step_fraction >= 0 && min_step_fraction <= 1)) {
    return Status::InvalidArgument("min_step_fraction: must be in [0, 1]");
  }
  return Status::Ok();
}

namespace {

// The box of `mask`'s nonzero pixels grown by `grow` on every side, within the mask.
cv::Rect GrownBox(const cv::Mat& mask, int grow) {
  cv::Rect box = cv::boundingRect(mask);
  box -= cv::Point(grow, grow);
  box += cv::Size(2 * grow, 2 * grow);
  return box & cv::Rect(0, 0, mask.cols, mask.rows);
}

// The bands read lie within gap_px + ring_px of the region (map px).
int BandReach(const RegionReliefParams& params) { return params.gap_px + params.ring_px + 1; }

}  // namespace

cv::Rect ReliefBox(const cv::Mat& mask, int shrink, const RegionReliefParams& params) {
  return GrownBox(mask, BandReach(params) * std::max(1, shrink));
}

Result<RegionRelief> MeasureRegionRelief(const cv::Mat& mask, const SceneDisparity& scene,
                                         const RegionReliefParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckRegionFitsScene(mask, scene));
  RegionRelief out;
  const cv::Mat whole = ShrinkToScene(mask, scene);
  if (cv::countNonZero(whole) == 0) return out;
  const cv::Rect roi = GrownBox(whole, BandReach(params));
  const cv::Mat region = whole(roi);
  const cv::Mat disparity = scene.disparity(roi);
  // Distances to the outline from inside and from outside.
  cv::Mat to_outside, to_region;
  cv::distanceTransform(region, to_outside, cv::DIST_L2, 3);
  cv::distanceTransform(~region, to_region, cv::DIST_L2, 3);
  // The trusted pixels of the inside band (1) and of the outside one (2).
  cv::Mat band = cv::Mat::zeros(region.size(), CV_8UC1);
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      if (!scene.Trusted(roi.x + x, roi.y + y)) continue;
      if (region.at<uchar>(y, x)) {
        if (to_outside.at<float>(y, x) <= params.inside_px) band.at<uchar>(y, x) = 1;
      } else {
        const float d = to_region.at<float>(y, x);
        if (d > params.gap_px && d <= params.gap_px + params.ring_px) band.at<uchar>(y, x) = 2;
      }
    }
  }
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(region.clone(), outlines, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  size_t length = 0;
  for (const std::vector<cv::Point>& outline : outlines) length += outline.size();
  const size_t step =
      std::max<size_t>(params.sample_step_px, (length + params.max_points - 1) / params.max_points);
  const cv::Rect all(0, 0, region.cols, region.rows);
  std::vector<double> inside, outside, point_disparities;
  for (const std::vector<cv::Point>& outline : outlines) {
    for (size_t i = 0; i < outline.size(); i += step) {
      const cv::Point p = outline[i];
      const cv::Rect window = cv::Rect(p.x - params.window_px, p.y - params.window_px,
                                       2 * params.window_px + 1, 2 * params.window_px + 1) &
                              all;
      inside.clear();
      outside.clear();
      for (int y = window.y; y < window.br().y; ++y) {
        const uchar* b = band.ptr<uchar>(y);
        const float* d = disparity.ptr<float>(y);
        for (int x = window.x; x < window.br().x; ++x) {
          if (b[x] == 1) inside.push_back(d[x]);
          if (b[x] == 2) outside.push_back(d[x]);
        }
      }
      if (inside.size() < 3 || outside.size() < 3) continue;
      ++out.points;
      const double near = Median(inside);
      out.steps += near > Median(outside) + params.step_px;
      point_disparities.push_back(near);
    }
  }
  out.median_disparity_px = Median(point_disparities);
  if (out.points < params.min_points) return out;
  out.step_fraction = static_cast<double>(out.steps) / out.points;
  const double gap = params.min_relative_gap;
  out.flat = out.step_fraction < params.min_step_fraction &&
             out.median_disparity_px * gap / (1 + gap) >= params.step_px;
  return out;
}

}  // namespace silhouette
