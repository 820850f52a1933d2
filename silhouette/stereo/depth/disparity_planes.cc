#include "silhouette/stereo/depth/disparity_planes.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

namespace silhouette {
namespace {

struct Sample {
  int x, y;
  float d;
};

// The plane through the most samples within `tolerance` (RANSAC over 3-sample planes),
// and how many it explains.
std::pair<DisparityPlane, int> FitPlane(const std::vector<Sample>& samples, double tolerance,
                                        int iterations, std::mt19937& rng) {
  DisparityPlane best;
  int best_count = 0;
  if (samples.size() < 3) return {best, 0};
  std::uniform_int_distribution<size_t> pick(0, samples.size() - 1);
  for (int it = 0; it < iterations; ++it) {
    const Sample &p = samples[pick(rng)], &q = samples[pick(rng)], &r = samples[pick(rng)];
    const cv::Matx33d a(p.x, p.y, 1, q.x, q.y, 1, r.x, r.y, 1);
    cv::Vec3d s;
    if (!cv::solve(a, cv::Vec3d(p.d, q.d, r.d), s)) continue;  // collinear
    const DisparityPlane plane{s[0], s[1], s[2]};
    int count = 0;
    for (const Sample& u : samples) count += std::abs(plane.At(u.x, u.y) - u.d) < tolerance;
    if (count > best_count) best_count = count, best = plane;
  }
  return {best, best_count};
}

// The 3 x 3 difference of the left block at (x, y) from the right view's at disparity
// d > 0 (rounded half up, as lround for positive d, without its library call).
int BlockDifference(const SceneDisparity& scene, int x, int y, double d) {
  const cv::Mat& image = scene.left_image;
  const cv::Mat& other = scene.right_image;
  const int shift = -static_cast<int>(d + 0.5);
  int sum = 0;
  for (int v = std::max(0, y - 1); v <= std::min(image.rows - 1, y + 1); ++v) {
    for (int u = std::max(0, x - 1); u <= std::min(image.cols - 1, x + 1); ++u) {
      const int w = std::clamp(u + shift, 0, image.cols - 1);
      sum += std::abs(image.at<uchar>(v, u) - other.at<uchar>(v, w));
    }
  }
  return sum;
}

}  // namespace

Status DisparityPlaneParams::Validate() const {
  if (!(min_plane_fraction > 0 && min_plane_fraction <= 1)) {
    return Status::InvalidArgument("min_plane_fraction: must be in (0, 1]");
  }
  if (!(min_textured_share >= 0 && min_textured_share <= 1)) {
    return Status::InvalidArgument("min_textured_share: must be in [0, 1]");
  }
  if (!(min_textured_plane_fraction > 0 && min_textured_plane_fraction <= 1)) {
    return Status::InvalidArgument("min_textured_plane_fraction: must be in (0, 1]");
  }
  if (!(plane_tolerance_px > 0) || !std::isfinite(plane_tolerance_px)) {
    return Status::InvalidArgument("plane_tolerance_px: must be positive");
  }
  if (max_planes < 1 || max_planes > 8) return Status::InvalidArgument("max_planes: in [1, 8]");
  if (ransac_iterations < 1) return Status::InvalidArgument("ransac_iterations: must be >= 1");
  if (max_ransac_samples < 3) return Status::InvalidArgument("max_ransac_samples: must be >= 3");
  return Status::Ok();
}

std::vector<DisparityPlane> FitDisparityPlanes(const SceneDisparity& scene, const cv::Mat& where,
                                               const DisparityPlaneParams& params) {
  std::vector<Sample> samples;
  for (int y = 0; y < where.rows; ++y) {
    for (int x = 0; x < where.cols; ++x) {
      if (where.at<uchar>(y, x) && scene.Trusted(x, y)) {
        samples.push_back({x, y, scene.disparity.at<float>(y, x)});
      }
    }
  }
  const int area = cv::countNonZero(where);
  const double trusted = static_cast<double>(samples.size());
  const bool textured =
      params.min_textured_share > 0 && trusted >= params.min_textured_share * area;
  std::mt19937 rng(params.seed);
  std::vector<DisparityPlane> planes;
  for (int k = 0; k < params.max_planes; ++k) {
    // Scored on an evenly spread subset; its share of inliers stands for all samples'.
    const size_t stride = std::max<size_t>(1, samples.size() / params.max_ransac_samples);
    std::vector<Sample> subset;
    for (size_t i = 0; i < samples.size(); i += stride) subset.push_back(samples[i]);
    const auto [plane, count] =
        FitPlane(subset, params.plane_tolerance_px, params.ransac_iterations, rng);
    const double explained =
        subset.empty() ? 0 : static_cast<double>(count) * samples.size() / subset.size();
    const bool surface = explained >= params.min_plane_fraction * area ||
                         (textured && explained >= params.min_textured_plane_fraction * trusted);
    if (!surface || count == 0) break;
    planes.push_back(plane);
    std::erase_if(samples, [&, p = plane](const Sample& u) {
      return std::abs(p.At(u.x, u.y) - u.d) < params.plane_tolerance_px;
    });
  }
  return planes;
}

bool NearerThanPlanes(const SceneDisparity& scene, const std::vector<DisparityPlane>& planes, int x,
                      int y, const DisparityPlaneParams& params) {
  const float d = scene.disparity.at<float>(y, x);
  if (!(d > 0)) return false;
  for (const DisparityPlane& p : planes) {
    if (d <= p.At(x, y) + params.plane_tolerance_px) return false;
  }
  const int own = BlockDifference(scene, x, y, d);
  for (const DisparityPlane& p : planes) {
    const double dp = p.At(x, y);
    if (dp > 0 && BlockDifference(scene, x, y, dp) <= own) return false;
  }
  return true;
}

}  // namespace silhouette
