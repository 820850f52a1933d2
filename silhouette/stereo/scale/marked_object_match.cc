#include "silhouette/stereo/scale/marked_object_match.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace silhouette {

Status MarkedObjectMatchParams::Validate() const {
  if (min_disparity_px < 0 || max_disparity_px < min_disparity_px) {
    return Status::InvalidArgument("min_disparity_px, max_disparity_px: need 0 <= min <= max");
  }
  if (max_samples < 1) {
    return Status::InvalidArgument("max_samples: must be >= 1, got " + std::to_string(max_samples));
  }
  if (!(max_mean_difference > 0 && max_mean_difference <= 765)) {
    return Status::InvalidArgument("max_mean_difference: must be in (0, 765]");
  }
  return Status::Ok();
}

Result<MarkedObjectMatch> MatchMarkedObject(const cv::Mat& left, const cv::Mat& right,
                                            const cv::Mat& left_mask,
                                            const MarkedObjectMatchParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (left.empty() || left.type() != CV_8UC3 || right.type() != CV_8UC3 ||
      left.size() != right.size()) {
    return Status::InvalidArgument("left, right: need two 8-bit BGR images of one size");
  }
  if (left_mask.type() != CV_8UC1 || left_mask.size() != left.size()) {
    return Status::InvalidArgument("mask: need an 8-bit single-channel mask of the left's size");
  }
  std::vector<cv::Point> pixels;
  cv::findNonZero(left_mask, pixels);
  if (pixels.empty()) return Status::InvalidArgument("mask: marks no pixel");
  const size_t stride =
      std::max<size_t>(1, pixels.size() / static_cast<size_t>(params.max_samples));
  std::vector<cv::Point> samples;
  for (size_t i = 0; i < pixels.size(); i += stride) samples.push_back(pixels[i]);

  // Each sample's differences at every disparity in turn: along one row of the right view,
  // the order its memory is in (the same sums as disparity by disparity, a few times
  // faster).
  const cv::Mat3b l = left, r = right;
  const int lo = params.min_disparity_px, hi = params.max_disparity_px;
  std::vector<int64_t> sums(hi - lo + 1, 0);
  std::vector<int> counts(hi - lo + 1, 0);  // samples still in the right image at d
  for (const cv::Point& p : samples) {
    const cv::Vec3b a = l(p);
    const cv::Vec3b* row = r[p.y];
    const int last = std::min(hi, p.x);
    for (int d = lo; d <= last; ++d) {
      const cv::Vec3b b = row[p.x - d];
      sums[d - lo] += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
    }
    if (last >= lo) ++counts[last - lo];
  }
  for (int i = hi - lo - 1; i >= 0; --i) counts[i] += counts[i + 1];
  int best_d = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int d = lo; d <= hi; ++d) {
    const int count = counts[d - lo];
    // At least half of the object must stay in the right image at this shift.
    if (2 * count < static_cast<int>(samples.size())) break;
    const double mean = static_cast<double>(sums[d - lo]) / count;
    if (mean < best) best = mean, best_d = d;
  }
  if (best_d < 0) {
    return Status::FailedPrecondition(
        "right image: the marked object leaves the image at every disparity in [" +
        std::to_string(params.min_disparity_px) + ", " + std::to_string(params.max_disparity_px) +
        "] px; mark it in a pair where it is seen whole in both views");
  }
  if (best > params.max_mean_difference) {
    char text[256];
    std::snprintf(text, sizeof(text),
                  "right image: the marked object is not found along its rows (best mean colour "
                  "difference %.1f at disparity %d px, most %.1f): it may be hidden in the right "
                  "view, or the pair is not rectified with this calibration",
                  best, best_d, params.max_mean_difference);
    return Status::FailedPrecondition(text);
  }
  MarkedObjectMatch out;
  out.disparity_px = best_d;
  out.mean_difference = best;
  out.right_mask = cv::Mat::zeros(left_mask.size(), CV_8UC1);
  const cv::Rect keep(best_d, 0, left_mask.cols - best_d, left_mask.rows);
  const cv::Mat shifted = left_mask(keep) != 0;
  shifted.copyTo(out.right_mask(cv::Rect(0, 0, keep.width, keep.height)));
  return out;
}

}  // namespace silhouette
