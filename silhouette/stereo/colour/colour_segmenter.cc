#include "silhouette/stereo/colour/colour_segmenter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "silhouette/stereo/colour/colour_image.h"
#include "silhouette/stereo/colour/image_noise.h"
#include "silhouette/stereo/colour/shaded_match.h"

namespace silhouette {
namespace {

Status FieldError(const char* field, const std::string& rule, double got) {
  return Status::InvalidArgument(std::string("colour_segmenter.") + field + ": " + rule + ", got " +
                                 std::to_string(got));
}

double SegmentDistance(const Rgb& x, const Rgb& mean, const ColourSegmenter::Params& p) {
  const internal::ShadedRegion m =
      internal::MakeShadedRegion(mean, p.gain_min, p.gain_max, p.tolerance_floor);
  return std::sqrt(internal::SegmentDistance2(static_cast<float>(x.z()), static_cast<float>(x.y()),
                                              static_cast<float>(x.x()), m));
}

Status CheckDescriptor(const ColourDescriptor& d, int palette_size) {
  if (d.regions.empty() || d.regions.size() > 2) {
    return Status::InvalidArgument("colour_segmenter: descriptor.regions: need 1 or 2, got " +
                                   std::to_string(d.regions.size()));
  }
  for (size_t i = 0; i < d.regions.size(); ++i) {
    const ColourDescriptor::Region& r = d.regions[i];
    const std::string at = "colour_segmenter: descriptor.regions[" + std::to_string(i) + "].";
    if (!r.mean.allFinite() || r.mean.minCoeff() < 0 || r.mean.maxCoeff() > 255) {
      return Status::InvalidArgument(at + "mean: must be finite in [0, 255]");
    }
    if (r.palette_index < 0 || r.palette_index >= palette_size) {
      return Status::InvalidArgument(at + "palette_index: must be in [0, " +
                                     std::to_string(palette_size) + "), got " +
                                     std::to_string(r.palette_index));
    }
    if (!(r.area_fraction >= 0 && r.area_fraction <= 1)) {
      return Status::InvalidArgument(at + "area_fraction: must be in [0, 1], got " +
                                     std::to_string(r.area_fraction));
    }
  }
  return Status::Ok();
}

// 0 = no match, 1 + r = matches region r (the nearer when both do).
cv::Mat MatchLabels(const cv::Mat& smoothed, const ColourDescriptor& d,
                    const ColourSegmenter::Params& p, const ModelPalette& palette,
                    double tolerance) {
  if (p.rule == ColourSegmenter::MatchRule::kPaletteIndex) {
    cv::Mat labels(smoothed.size(), CV_8UC1);
    const cv::Mat index = *palette.AssignImage(smoothed);  // checked by the caller
    const int i0 = d.regions[0].palette_index;
    const int i1 = d.regions.size() > 1 ? d.regions[1].palette_index : -1;
    for (int y = 0; y < index.rows; ++y) {
      const uint8_t* idx = index.ptr<uint8_t>(y);
      uint8_t* out = labels.ptr<uint8_t>(y);
      for (int x = 0; x < index.cols; ++x) out[x] = idx[x] == i0 ? 1 : idx[x] == i1 ? 2 : 0;
    }
    return labels;
  }
  std::vector<internal::ShadedRegion> regions;
  for (const ColourDescriptor::Region& r : d.regions) {
    regions.push_back(
        internal::MakeShadedRegion(r.mean, p.gain_min, p.gain_max, p.tolerance_floor));
  }
  return internal::ShadedMatchLabels(smoothed, regions, tolerance);
}

// The found colours and colour similarity of the matched pixels of `region` (CV_8UC1,
// nonzero inside; `labels` from MatchLabels, all three the same size) into `out`.
void DescribeRegion(const ColourSegmenter& segmenter, const ModelPalette& palette,
                    const cv::Mat& bgr, const cv::Mat& labels, const cv::Mat& region,
                    const ColourDescriptor& descriptor, double tolerance, ColourSegmentation* out) {
  std::array<long long, 2> count = {0, 0};
  std::array<std::array<long long, 3>, 2> sum = {};  // B, G, R
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = region.ptr<uint8_t>(y);
    const uint8_t* lab = labels.ptr<uint8_t>(y);
    const uint8_t* src = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (!in[x] || lab[x] == 0) continue;
      const int r = lab[x] - 1;
      ++count[r];
      for (int c = 0; c < 3; ++c) sum[r][c] += src[3 * x + c];
    }
  }
  const long long matched = count[0] + count[1];
  out->found.regions.clear();
  for (size_t r = 0; r < descriptor.regions.size(); ++r) {
    ColourDescriptor::Region f;
    if (count[r] > 0) {
      f.mean = Rgb(sum[r][2], sum[r][1], sum[r][0]) / static_cast<double>(count[r]);
      f.palette_index = palette.Assign(f.mean);
      f.area_fraction = static_cast<double>(count[r]) / matched;
    } else {
      f.mean = Rgb::Zero();
    }
    out->found.regions.push_back(f);
  }
  out->colour_similarity = segmenter.ColourSimilarity(descriptor, out->found, tolerance);
}

// SegmentRegions() after its checks.
Result<std::vector<ColourSegmentation>> SegmentChecked(const ColourSegmenter& segmenter,
                                                       const ModelPalette& palette,
                                                       const cv::Mat& bgr, const cv::Mat& smoothed,
                                                       const ColourDescriptor& descriptor,
                                                       double tolerance, int max_regions) {
  const ColourSegmenter::Params& p = segmenter.params();
  const cv::Mat labels = MatchLabels(smoothed, descriptor, p, palette, tolerance);

  // Connected regions of matching pixels (either colour) with their areas and counts of
  // first-colour pixels. (connectedComponents and one pass of ours: ~9x faster than
  // connectedComponentsWithStats, whose centroids and boxes are not needed.)
  cv::Mat components;
  const int n = cv::connectedComponents(labels != 0, components, 8, CV_32S);
  std::vector<long long> area(n, 0), first(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* lab = labels.ptr<uint8_t>(y);
    const int* comp = components.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      ++area[comp[x]];
      first[comp[x]] += lab[x] == 1;
    }
  }
  const double min_px = std::max(1.0, p.min_object_fraction * bgr.total());
  // The object: the most pixels, weighted by how well the region's share of each colour
  // agrees with the descriptor's (the intersection sum_r min(share_r, f_r), 1 for a
  // one-colour descriptor). Ours: the first colour's count alone took a grey floor
  // or distractor for a robot whose head is that grey.
  const double f0 = descriptor.regions.size() > 1 ? descriptor.regions[0].area_fraction : 1.0;
  std::vector<std::pair<double, int>> ranked;  // (score, component)
  for (int c = 1; c < n; ++c) {
    if (area[c] < min_px || first[c] < min_px) continue;
    const double share = static_cast<double>(first[c]) / area[c];
    const double agreement = std::min(share, f0) + std::min(1 - share, 1 - f0);
    ranked.emplace_back(agreement * static_cast<double>(area[c]), c);
  }
  if (ranked.empty()) {
    long long largest = 0;
    for (int c = 1; c < n; ++c) largest = std::max(largest, first[c]);
    return Status::NotFound(
        "colour_segmenter: no region of the descriptor's colours found: the largest connected "
        "match of its first colour has " +
        std::to_string(largest) + " px, need " +
        std::to_string(static_cast<long long>(std::ceil(min_px))) +
        " (min_object_fraction of the image)");
  }
  // Best first; equal scores in component order, as a single best was chosen before.
  const size_t kept = std::min(ranked.size(), static_cast<size_t>(max_regions));
  std::partial_sort(ranked.begin(), ranked.begin() + kept, ranked.end(),
                    [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first : a.second < b.second;
                    });
  std::vector<ColourSegmentation> out(kept);
  for (size_t i = 0; i < kept; ++i) {
    ColourSegmentation& s = out[i];
    s.mask = components == ranked[i].second;
    s.box = cv::boundingRect(s.mask);
    DescribeRegion(segmenter, palette, bgr(s.box), labels(s.box), s.mask(s.box), descriptor,
                   tolerance, &s);
    s.boundary = LargestOuterBoundary(s.mask);
  }
  return out;
}

}  // namespace

std::vector<cv::Point> LargestOuterBoundary(const cv::Mat& mask) {
  // Traced within the mask's box only (findContours pads its input with zeros, so the
  // outline is the one of the whole mask): a small region of a 640 x 480 mask costs a
  // fraction of the full trace.
  const cv::Rect box = cv::boundingRect(mask);
  std::vector<std::vector<cv::Point>> contours;
  if (box.area() == 0) return {};
  cv::findContours(mask(box), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, box.tl());
  std::vector<cv::Point> boundary;
  double best_contour_area = -1;
  for (std::vector<cv::Point>& c : contours) {
    const double a = cv::contourArea(c);
    if (a > best_contour_area) {
      best_contour_area = a;
      boundary = std::move(c);
    }
  }
  return boundary;
}

cv::Mat LargestConnectedRegion(const cv::Mat& mask) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int c = 1; c < n; ++c) {
    if (largest == 0 ||
        stats.at<int>(c, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) {
      largest = c;
    }
  }
  return largest == 0 ? cv::Mat(cv::Mat::zeros(mask.size(), CV_8UC1)) : cv::Mat(labels == largest);
}

Status ColourSegmenter::Params::Validate() const {
  if (rule != MatchRule::kShadedMean && rule != MatchRule::kPaletteIndex) {
    return FieldError("rule", "must be kShadedMean or kPaletteIndex", static_cast<int>(rule));
  }
  if (!(gain_min > 0 && gain_min <= 1))
    return FieldError("gain_min", "must be in (0, 1]", gain_min);
  if (!(gain_max >= 1 && std::isfinite(gain_max))) {
    return FieldError("gain_max", "must be finite and >= 1", gain_max);
  }
  if (!(tolerance_floor > 0 && tolerance_floor <= 1)) {
    return FieldError("tolerance_floor", "must be in (0, 1]", tolerance_floor);
  }
  if (!(colour_tolerance > 0 && colour_tolerance <= 442)) {
    return FieldError("colour_tolerance", "must be in (0, 442]", colour_tolerance);
  }
  if (!(noise_tolerance_factor >= 0 && std::isfinite(noise_tolerance_factor))) {
    return FieldError("noise_tolerance_factor", "must be finite and >= 0", noise_tolerance_factor);
  }
  if (!(min_colour_tolerance > 0 && min_colour_tolerance <= colour_tolerance)) {
    return FieldError("min_colour_tolerance", "must be in (0, colour_tolerance]",
                      min_colour_tolerance);
  }
  SILHOUETTE_RETURN_IF_ERROR(
      internal::CheckMedianAperture(median_blur_px, "colour_segmenter.median_blur_px"));
  if (!(min_object_fraction >= 0 && min_object_fraction < 1)) {
    return FieldError("min_object_fraction", "must be in [0, 1)", min_object_fraction);
  }
  if (!(similarity_sigma > 0 && std::isfinite(similarity_sigma))) {
    return FieldError("similarity_sigma", "must be positive and finite", similarity_sigma);
  }
  return Status::Ok();
}

double ColourSegmenter::ColourSimilarity(const ColourDescriptor& stored,
                                         const ColourDescriptor& found, double tolerance) const {
  const double sigma =
      params_.similarity_sigma * (tolerance > 0 ? tolerance / params_.colour_tolerance : 1.0);
  double total = 0;
  for (const ColourDescriptor::Region& r : stored.regions) total += r.area_fraction;
  double weighted = 0, weights = 0;
  for (size_t r = 0; r < stored.regions.size(); ++r) {
    const double f = total > 0 ? stored.regions[r].area_fraction : 1.0;  // else equal weights
    weights += f;
    if (r >= found.regions.size() || found.regions[r].palette_index < 0) continue;
    const double d = SegmentDistance(found.regions[r].mean, stored.regions[r].mean, params_);
    weighted += f * std::exp(-d * d / (2 * sigma * sigma));
  }
  return weights > 0 ? std::clamp(weighted / weights, 0.0, 1.0) : 0.0;
}

double ColourSegmenter::Tolerance(double noise_sigma) const {
  if (params_.noise_tolerance_factor == 0) return params_.colour_tolerance;
  return std::clamp(params_.noise_tolerance_factor * noise_sigma, params_.min_colour_tolerance,
                    params_.colour_tolerance);
}

namespace {

// The checks Segment() and Describe() share: Params, image, descriptor, noise.
Status CheckInputs(const ColourSegmenter& segmenter, const cv::Mat& bgr,
                   const ColourDescriptor& descriptor, double noise_sigma) {
  SILHOUETTE_RETURN_IF_ERROR(segmenter.params().Validate());
  SILHOUETTE_RETURN_IF_ERROR(internal::CheckBgrImage(bgr, "colour_segmenter"));
  SILHOUETTE_RETURN_IF_ERROR(CheckDescriptor(descriptor, segmenter.palette().size()));
  if (!std::isfinite(noise_sigma)) {
    return Status::InvalidArgument("colour_segmenter: noise_sigma must be finite");
  }
  return Status::Ok();
}

// `segment()`, with OpenCV's and the standard library's exceptions as Internal.
template <typename F>
auto Guarded(F segment) -> decltype(segment()) {
  try {
    return segment();
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("colour_segmenter: OpenCV: ") + e.what());
  } catch (const std::exception& e) {
    return Status::Internal(std::string("colour_segmenter: ") + e.what());
  }
}

}  // namespace

Result<ColourSegmentation> ColourSegmenter::Segment(const cv::Mat& bgr,
                                                    const ColourDescriptor& descriptor,
                                                    double noise_sigma) const {
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ColourSegmentation> regions,
                              SegmentRegions(bgr, descriptor, 1, noise_sigma));
  return std::move(regions.front());
}

Result<std::vector<ColourSegmentation>> ColourSegmenter::SegmentRegions(
    const cv::Mat& bgr, const ColourDescriptor& descriptor, int max_regions,
    double noise_sigma) const {
  // Checked first: Smoothed() needs valid Params and a BGR image.
  SILHOUETTE_RETURN_IF_ERROR(CheckInputs(*this, bgr, descriptor, noise_sigma));
  return Guarded([&]() -> Result<std::vector<ColourSegmentation>> {
    return SegmentRegions(bgr, Smoothed(bgr), descriptor, max_regions, noise_sigma);
  });
}

Result<std::vector<ColourSegmentation>> ColourSegmenter::SegmentRegions(
    const cv::Mat& bgr, const cv::Mat& smoothed, const ColourDescriptor& descriptor,
    int max_regions, double noise_sigma) const {
  SILHOUETTE_RETURN_IF_ERROR(CheckInputs(*this, bgr, descriptor, noise_sigma));
  if (max_regions < 1) {
    return Status::InvalidArgument("colour_segmenter: max_regions must be >= 1, got " +
                                   std::to_string(max_regions));
  }
  if (smoothed.size() != bgr.size() || smoothed.type() != bgr.type()) {
    return Status::InvalidArgument(
        "colour_segmenter: smoothed image must be of the image's size and type");
  }
  return Guarded([&]() -> Result<std::vector<ColourSegmentation>> {
    return SegmentChecked(*this, palette_, bgr, smoothed, descriptor, ToleranceOf(bgr, noise_sigma),
                          max_regions);
  });
}

cv::Mat ColourSegmenter::Smoothed(const cv::Mat& bgr) const {
  return internal::MedianSmoothed(bgr, params_.median_blur_px);
}

Result<ColourSegmentation> ColourSegmenter::Describe(const cv::Mat& bgr, const cv::Mat& mask,
                                                     const ColourDescriptor& descriptor,
                                                     double noise_sigma) const {
  SILHOUETTE_RETURN_IF_ERROR(CheckInputs(*this, bgr, descriptor, noise_sigma));
  if (mask.type() != CV_8UC1 || mask.size() != bgr.size()) {
    return Status::InvalidArgument("colour_segmenter: mask must be CV_8UC1 of the image's size");
  }
  return Guarded([&]() -> Result<ColourSegmentation> {
    ColourSegmentation out;
    out.mask = mask != 0;
    out.box = cv::boundingRect(out.mask);
    out.boundary = LargestOuterBoundary(out.mask);
    // Only the mask's box, and the pixels the median reaches from it, are matched.
    const int reach = params_.median_blur_px / 2;
    const cv::Rect matched = (out.box + cv::Size(2 * reach, 2 * reach) - cv::Point(reach, reach)) &
                             cv::Rect(0, 0, bgr.cols, bgr.rows);
    const double tolerance = ToleranceOf(bgr, noise_sigma);
    const cv::Mat labels =
        MatchLabels(Smoothed(bgr(matched)), descriptor, params_, palette_, tolerance);
    DescribeRegion(*this, palette_, bgr(matched), labels, out.mask(matched), descriptor, tolerance,
                   &out);
    return out;
  });
}

double ColourSegmenter::ToleranceOf(const cv::Mat& bgr, double noise_sigma) const {
  if (noise_sigma >= 0 || params_.noise_tolerance_factor == 0) return Tolerance(noise_sigma);
  // An image below 8 x 8 has no noise estimate: the largest tolerance.
  const Result<double> estimated = EstimateImageNoise(bgr);
  return estimated.ok() ? Tolerance(*estimated) : params_.colour_tolerance;
}

}  // namespace silhouette
