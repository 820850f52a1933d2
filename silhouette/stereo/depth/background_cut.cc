#include "silhouette/stereo/depth/background_cut.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace silhouette {
namespace {

struct Plane {
  double a = 0, b = 0, c = 0;  // d = a x + b y + c
  double At(int x, int y) const { return a * x + b * y + c; }
};

struct Sample {
  int x, y;
  float d;
};

// The plane through the most samples within `tolerance` (RANSAC over 3-sample planes),
// and how many it explains.
std::pair<Plane, int> FitPlane(const std::vector<Sample>& samples, double tolerance, int iterations,
                               std::mt19937& rng) {
  Plane best;
  int best_count = 0;
  if (samples.size() < 3) return {best, 0};
  std::uniform_int_distribution<size_t> pick(0, samples.size() - 1);
  for (int it = 0; it < iterations; ++it) {
    const Sample &p = samples[pick(rng)], &q = samples[pick(rng)], &r = samples[pick(rng)];
    const cv::Matx33d a(p.x, p.y, 1, q.x, q.y, 1, r.x, r.y, 1);
    cv::Vec3d s;
    if (!cv::solve(a, cv::Vec3d(p.d, q.d, r.d), s)) continue;  // collinear
    const Plane plane{s[0], s[1], s[2]};
    int count = 0;
    for (const Sample& u : samples) count += std::abs(plane.At(u.x, u.y) - u.d) < tolerance;
    if (count > best_count) best_count = count, best = plane;
  }
  return {best, best_count};
}

}  // namespace

Status BackgroundCutParams::Validate() const {
  if (!(min_plane_fraction > 0 && min_plane_fraction <= 1)) {
    return Status::InvalidArgument("min_plane_fraction: must be in (0, 1]");
  }
  if (!(plane_tolerance_px > 0) || !std::isfinite(plane_tolerance_px)) {
    return Status::InvalidArgument("plane_tolerance_px: must be positive");
  }
  if (max_planes < 1 || max_planes > 8) return Status::InvalidArgument("max_planes: in [1, 8]");
  if (ransac_iterations < 1) return Status::InvalidArgument("ransac_iterations: must be >= 1");
  if (max_ransac_samples < 3) return Status::InvalidArgument("max_ransac_samples: must be >= 3");
  if (!(min_texture >= 0) || !(texture_noise_factor >= 0) || !std::isfinite(min_texture) ||
      !std::isfinite(texture_noise_factor)) {
    return Status::InvalidArgument("min_texture, texture_noise_factor: must be >= 0");
  }
  if (margin_px < 0 || margin_px > 16) return Status::InvalidArgument("margin_px: in [0, 16]");
  return Status::Ok();
}

Result<BackgroundCut> CutBackground(const cv::Mat& mask, const SceneDisparity& scene,
                                    double noise_sigma, const BackgroundCutParams& params) {
  const cv::Mat& disparity = scene.disparity;
  const cv::Mat& texture = scene.texture;
  const cv::Mat& image = scene.left_image;
  const cv::Mat& other = scene.right_image;
  const int shrink = scene.shrink;
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (mask.empty() || mask.type() != CV_8UC1) {
    return Status::InvalidArgument("mask: need a non-empty 8-bit single-channel mask");
  }
  if (disparity.type() != CV_32F || texture.type() != CV_32F ||
      disparity.size() != texture.size() || image.type() != CV_8UC1 || other.type() != CV_8UC1 ||
      image.size() != disparity.size() || other.size() != disparity.size() || shrink < 1 ||
      disparity.cols != std::max(1, mask.cols / shrink) ||
      disparity.rows != std::max(1, mask.rows / shrink)) {
    return Status::InvalidArgument(
        "scene: need disparity, texture and image maps of the mask's size divided by shrink");
  }
  BackgroundCut out;
  out.mask = mask != 0;
  cv::Mat region;
  cv::resize(out.mask, region, disparity.size(), 0, 0, cv::INTER_AREA);
  region = region > 127;
  const int area = cv::countNonZero(region);
  if (area == 0) return out;
  const double min_texture =
      std::max(params.min_texture, noise_sigma > 0 ? params.texture_noise_factor * noise_sigma : 0);

  std::vector<Sample> samples;
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      const float d = disparity.at<float>(y, x);
      if (region.at<uchar>(y, x) && d > 0 && texture.at<float>(y, x) >= min_texture) {
        samples.push_back({x, y, d});
      }
    }
  }
  std::mt19937 rng(params.seed);
  std::vector<Plane> planes;
  for (int k = 0; k < params.max_planes; ++k) {
    // Scored on an evenly spread subset; its share of inliers stands for all samples'.
    const size_t stride = std::max<size_t>(1, samples.size() / params.max_ransac_samples);
    std::vector<Sample> subset;
    for (size_t i = 0; i < samples.size(); i += stride) subset.push_back(samples[i]);
    const auto [plane, count] =
        FitPlane(subset, params.plane_tolerance_px, params.ransac_iterations, rng);
    const double explained =
        subset.empty() ? 0 : static_cast<double>(count) * samples.size() / subset.size();
    if (explained < params.min_plane_fraction * area) break;
    planes.push_back(plane);
    std::erase_if(samples, [&, p = plane](const Sample& u) {
      return std::abs(p.At(u.x, u.y) - u.d) < params.plane_tolerance_px;
    });
  }
  out.planes = static_cast<int>(planes.size());
  if (planes.empty()) return out;

  // The 3 x 3 difference of the pixel's block from the right view's at disparity d.
  const auto difference = [&](int x, int y, double d) {
    const int shift = -static_cast<int>(std::lround(d));
    int sum = 0;
    for (int v = std::max(0, y - 1); v <= std::min(image.rows - 1, y + 1); ++v) {
      for (int u = std::max(0, x - 1); u <= std::min(image.cols - 1, x + 1); ++u) {
        const int w = std::clamp(u + shift, 0, image.cols - 1);
        sum += std::abs(image.at<uchar>(v, u) - other.at<uchar>(v, w));
      }
    }
    return sum;
  };
  // Nearer than every background plane, and matching better there than on the planes:
  // the object's own (its edges, its paint borders).
  const auto nearer = [&](int x, int y) {
    const float d = disparity.at<float>(y, x);
    if (!(d > 0)) return false;
    for (const Plane& p : planes) {
      if (d <= p.At(x, y) + params.plane_tolerance_px) return false;
    }
    const int own = difference(x, y, d);
    for (const Plane& p : planes) {
      const double dp = p.At(x, y);
      if (dp > 0 && difference(x, y, dp) <= own) return false;
    }
    return true;
  };
  // Each textured pixel of the region is either background or nearer (the object's).
  cv::Mat background = cv::Mat::zeros(region.size(), CV_8UC1);
  cv::Mat near = cv::Mat::zeros(region.size(), CV_8UC1);
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      if (region.at<uchar>(y, x) && texture.at<float>(y, x) >= min_texture) {
        (nearer(x, y) ? near : background).at<uchar>(y, x) = 255;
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
