#include "silhouette/stereo/depth/background_cut.h"

#include <opencv2/imgproc.hpp>
#include <vector>

namespace silhouette {

Status BackgroundCutParams::Validate() const {
  if (Status st = planes.Validate(); !st.ok()) return Status(st.code(), "planes." + st.message());
  if (margin_px < 0 || margin_px > 16) return Status::InvalidArgument("margin_px: in [0, 16]");
  return Status::Ok();
}

Result<BackgroundCut> CutBackground(const cv::Mat& mask, const SceneDisparity& scene,
                                    const BackgroundCutParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckRegionFitsScene(mask, scene));
  BackgroundCut out;
  out.mask = mask != 0;
  const cv::Mat region = ShrinkToScene(mask, scene);
  if (cv::countNonZero(region) == 0) return out;
  const std::vector<DisparityPlane> planes = FitDisparityPlanes(scene, region, params.planes);
  out.planes = static_cast<int>(planes.size());
  if (planes.empty()) return out;

  // Each textured pixel of the region is either background or nearer (the object's).
  cv::Mat background = cv::Mat::zeros(region.size(), CV_8UC1);
  cv::Mat near = cv::Mat::zeros(region.size(), CV_8UC1);
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      if (region.at<uchar>(y, x) && scene.texture.at<float>(y, x) >= scene.min_texture) {
        (NearerThanPlanes(scene, planes, x, y, params.planes) ? near : background).at<uchar>(y, x) =
            255;
      }
    }
  }
  const cv::Mat margin = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * params.margin_px + 1, 2 * params.margin_px + 1));
  cv::Mat widened;
  cv::dilate(background, widened, margin);
  cv::Mat rest = region & ~widened;
  cv::morphologyEx(rest, rest, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(rest, labels, stats, centroids, 8, CV_32S);
  std::vector<int> near_pixels(n, 0);
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      const int label = labels.at<int>(y, x);
      if (label > 0 && near.at<uchar>(y, x)) ++near_pixels[label];
    }
  }
  int best = 0;
  for (int i = 1; i < n; ++i) {
    const auto area_of = [&](int j) { return j > 0 ? stats.at<int>(j, cv::CC_STAT_AREA) : 0; };
    if (near_pixels[i] > near_pixels[best] ||
        (near_pixels[i] == near_pixels[best] && area_of(i) > area_of(best))) {
      best = i;
    }
  }
  cv::Mat kept = cv::Mat::zeros(region.size(), CV_8UC1);
  if (best > 0) {
    kept = labels == best;
    // Grown back over what the margin took and was not background itself, then by one
    // pixel: the matcher's block gives an edge's first pixel the wall's disparity.
    const cv::Mat allowed = region & ~background;
    const cv::Mat step = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    for (int i = 0; i < params.margin_px + 1; ++i) {
      cv::dilate(kept, kept, step);
      kept &= allowed;
    }
    cv::dilate(kept, kept, step);
    kept &= region;
  }
  cv::Mat full;
  cv::resize(kept, full, out.mask.size(), 0, 0, cv::INTER_NEAREST);
  out.mask &= full;
  return out;
}

}  // namespace silhouette
