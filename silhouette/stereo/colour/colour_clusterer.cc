#include "silhouette/stereo/colour/colour_clusterer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "silhouette/stereo/colour/colour_image.h"
#include "silhouette/stereo/colour/shaded_match.h"

namespace silhouette {
namespace {

constexpr uint8_t kNone = 255;     // "no kept colour" in the kept-colour image
constexpr uint8_t kDropped = 255;  // a pixel of no shading line (RefitShadingLines)

Status FieldError(const char* field, const std::string& rule, double got) {
  return Status::InvalidArgument(std::string("colour_clusterer.") + field + ": " + rule + ", got " +
                                 std::to_string(got));
}

// The pixels of one model colour that survive the size rule.
struct ColourArea {
  int palette_index = -1;
  long long area = 0;
  std::array<double, 3> bgr_sum = {0, 0, 0};
  std::vector<int> folded;  // model colours merged into this one (MergeShades)
};

// The shades { k mean : k in [1/3, 3] } of a colour, the tolerance scaled with k as
// ColourSegmenter does: what folding and the shading lines compare with.
internal::ShadedRegion LineShades(const Rgb& mean) {
  return internal::MakeShadedRegion(mean, 1.0 / 3, 3.0, 1.0 / 3);
}

// Whether `colour` (R, G, B) is a shade of `of`: within `tolerance` of LineShades(of).
bool IsShadeOf(const Rgb& colour, const Rgb& of, double tolerance) {
  const float d2 =
      internal::SegmentDistance2(static_cast<float>(colour[2]), static_cast<float>(colour[1]),
                                 static_cast<float>(colour[0]), LineShades(of));
  return d2 <= tolerance * tolerance;
}

// Folds every colour whose mean is a shade of a larger colour's (within `tolerance`
// of { k m : k in [1/3, 3] }, the tolerance scaled with k as ColourSegmenter does) into
// that colour; 0: none. `areas` is sorted by area, largest first, and stays so.
void MergeShades(double tolerance, std::vector<ColourArea>* areas) {
  if (tolerance <= 0) return;
  std::vector<ColourArea> merged;
  for (const ColourArea& a : *areas) {
    const double n = static_cast<double>(a.area);
    bool folded = false;
    for (ColourArea& into : merged) {
      const double m = static_cast<double>(into.area);
      if (IsShadeOf(Rgb(a.bgr_sum[2], a.bgr_sum[1], a.bgr_sum[0]) / n,
                    Rgb(into.bgr_sum[2], into.bgr_sum[1], into.bgr_sum[0]) / m, tolerance)) {
        into.area += a.area;
        for (int c = 0; c < 3; ++c) into.bgr_sum[c] += a.bgr_sum[c];
        into.folded.push_back(a.palette_index);
        into.folded.insert(into.folded.end(), a.folded.begin(), a.folded.end());
        folded = true;
        break;
      }
    }
    if (!folded) merged.push_back(a);
  }
  std::stable_sort(merged.begin(), merged.end(),
                   [](const ColourArea& a, const ColourArea& b) { return a.area > b.area; });
  areas->swap(merged);
}

// One colour of the descriptor after RefitShadingLines: its mean and pixel count.
struct ShadingLine {
  Rgb mean = Rgb::Zero();  // R, G, B
  long long count = 0;
};

float LineDistance2(const cv::Vec3f& bgr, const internal::ShadedRegion& shades) {
  return internal::SegmentDistance2(bgr[0], bgr[1], bgr[2], shades);
}

// The kept pixels re-split into at most two shading lines (see the header): k-means
// under the segmenter's distance to { k m }, started from `start` (one or two means),
// one mean first split in two along its pixels' main chromaticity axis. `smoothed` are
// the pixels' median-smoothed colours (assignment), `raw` their colours (means).
std::vector<ShadingLine> RefitShadingLines(const std::vector<cv::Vec3f>& smoothed,
                                           const std::vector<cv::Vec3f>& raw,
                                           std::vector<Rgb> start, double merge_tolerance,
                                           double second_min_ratio,
                                           std::vector<uint8_t>* assigned) {
  const size_t n = smoothed.size();
  std::vector<uint8_t>& line = *assigned;
  line.assign(n, 0);
  if (start.size() == 1) {
    // Chromaticities c = x / sum(x); their covariance's main axis.
    Eigen::Vector3d mean_c = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> chroma(n);
    for (size_t i = 0; i < n; ++i) {
      const cv::Vec3f& x = smoothed[i];
      const double sum = std::max(1.0, double(x[0]) + x[1] + x[2]);
      chroma[i] = Eigen::Vector3d(x[0], x[1], x[2]) / sum;
      mean_c += chroma[i];
    }
    mean_c /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& c : chroma) cov += (c - mean_c) * (c - mean_c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
    const Eigen::Vector3d axis = eigen.eigenvectors().col(2);
    Rgb sum[2] = {Rgb::Zero(), Rgb::Zero()};
    long long count[2] = {0, 0};
    for (size_t i = 0; i < n; ++i) {
      const int side = (chroma[i] - mean_c).dot(axis) > 0 ? 1 : 0;
      sum[side] += Rgb(raw[i][2], raw[i][1], raw[i][0]);
      ++count[side];
    }
    if (count[0] == 0 || count[1] == 0) return {{start[0], static_cast<long long>(n)}};
    start = {sum[0] / double(count[0]), sum[1] / double(count[1])};
  }
  std::vector<ShadingLine> lines(start.size());
  for (size_t j = 0; j < start.size(); ++j) lines[j].mean = start[j];
  constexpr int kIterations = 10;
  for (int it = 0; it < kIterations; ++it) {
    std::vector<internal::ShadedRegion> shades;
    for (const ShadingLine& l : lines) shades.push_back(LineShades(l.mean));
    bool changed = it == 0;
    std::vector<Rgb> sum(lines.size(), Rgb::Zero());
    std::vector<long long> count(lines.size(), 0);
    for (size_t i = 0; i < n; ++i) {
      uint8_t best = 0;
      float best_d2 = LineDistance2(smoothed[i], shades[0]);
      for (size_t j = 1; j < shades.size(); ++j) {
        const float d2 = LineDistance2(smoothed[i], shades[j]);
        if (d2 < best_d2) best_d2 = d2, best = static_cast<uint8_t>(j);
      }
      changed = changed || best != line[i];
      line[i] = best;
      sum[best] += Rgb(raw[i][2], raw[i][1], raw[i][0]);
      ++count[best];
    }
    for (size_t j = 0; j < lines.size(); ++j) {
      lines[j].count = count[j];
      if (count[j] > 0) lines[j].mean = sum[j] / static_cast<double>(count[j]);
    }
    if (!changed) break;
  }
  if (lines.size() == 2 && lines[1].count > lines[0].count) {
    std::swap(lines[0], lines[1]);
    for (uint8_t& l : line) l = static_cast<uint8_t>(1 - l);
  }
  if (lines.size() == 2) {
    const Rgb& m = lines[1].mean;
    const bool merge = IsShadeOf(m, lines[0].mean, merge_tolerance);
    if (merge) {
      const double total = static_cast<double>(lines[0].count + lines[1].count);
      lines[0].mean = (lines[0].mean * lines[0].count + m * lines[1].count) / total;
      lines[0].count += lines[1].count;
    }
    if (merge || lines[1].count < second_min_ratio * lines[0].count) {
      lines.resize(1);
      for (uint8_t& l : line) l = l == 0 || merge ? 0 : kDropped;
    }
  }
  return lines;
}

// The background rule of the header: 255 on every pixel whose model-colour region does
// not touch the image border. (Labels only, and the border read for the labels that
// touch it: ~6x faster than connectedComponentsWithStats's boxes.)
cv::Mat AwayFromBorder(const cv::Mat& palette_index, int palette_size) {
  std::vector<long long> count(palette_size, 0);
  for (int y = 0; y < palette_index.rows; ++y) {
    const uint8_t* idx = palette_index.ptr<uint8_t>(y);
    for (int x = 0; x < palette_index.cols; ++x) ++count[idx[x]];
  }
  cv::Mat out = cv::Mat::zeros(palette_index.size(), CV_8UC1);
  cv::Mat labels;
  const int last_row = palette_index.rows - 1, last_col = palette_index.cols - 1;
  for (int p = 0; p < palette_size; ++p) {
    if (count[p] == 0) continue;
    const int n = cv::connectedComponents(palette_index == p, labels, 8, CV_32S);
    std::vector<uint8_t> inner(n, 1);
    inner[0] = 0;
    for (int x = 0; x <= last_col; ++x) {
      inner[labels.at<int>(0, x)] = inner[labels.at<int>(last_row, x)] = 0;
    }
    for (int y = 0; y <= last_row; ++y) {
      inner[labels.at<int>(y, 0)] = inner[labels.at<int>(y, last_col)] = 0;
    }
    for (int y = 0; y < labels.rows; ++y) {
      const int* lab = labels.ptr<int>(y);
      uint8_t* o = out.ptr<uint8_t>(y);
      for (int x = 0; x < labels.cols; ++x) o[x] |= inner[lab[x]] ? 255 : 0;
    }
  }
  return out;
}

// Cluster() after its checks (a given mask is CV_8UC1 of the image's size).
Result<ColourClustering> ClusterChecked(const ColourClusterer::Params& params,
                                        const ModelPalette& palette, const cv::Mat& bgr,
                                        const cv::Mat& given_mask) {
  ColourClustering out;
  const cv::Mat smoothed = internal::MedianSmoothed(bgr, params.median_blur_px);
  SILHOUETTE_ASSIGN_OR_RETURN(out.palette_index, palette.AssignImage(smoothed));
  const cv::Mat object_mask =
      given_mask.empty() ? AwayFromBorder(out.palette_index, palette.size()) : given_mask;
  const long long object_pixels = cv::countNonZero(object_mask);
  if (object_pixels == 0) {
    return given_mask.empty() ? Status::NotFound(
                                    "colour_clusterer: every colour region touches the image "
                                    "border (background); give an object mask")
                              : Status::InvalidArgument("colour_clusterer: object mask is empty");
  }

  // Work inside the object's bounding box; `inside` is 255 on object pixels there.
  const cv::Rect roi = cv::boundingRect(object_mask);
  const cv::Mat index = out.palette_index(roi);
  const cv::Mat inside = object_mask(roi) != 0;
  std::vector<long long> count(palette.size(), 0);
  for (int y = 0; y < roi.height; ++y) {
    const uint8_t* idx = index.ptr<uint8_t>(y);
    const uint8_t* in = inside.ptr<uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) count[idx[x]] += in[x] != 0;
  }

  // Connected regions per model colour; survivors are written into `kept` (their colour).
  const double min_area = std::max(1.0, params.min_region_fraction * object_pixels);
  cv::Mat kept(roi.size(), CV_8UC1, cv::Scalar(kNone));
  std::vector<ColourArea> areas;
  cv::Mat colour_pixels, labels, stats, centroids;
  for (int p = 0; p < palette.size(); ++p) {
    if (count[p] < min_area) continue;  // no region of p can be large enough
    cv::bitwise_and(index == p, inside, colour_pixels);
    const int n =
        cv::connectedComponentsWithStats(colour_pixels, labels, stats, centroids, 8, CV_32S);
    std::vector<uint8_t> keep(n, 0);
    bool any = false;
    for (int l = 1; l < n; ++l) {
      keep[l] = stats.at<int>(l, cv::CC_STAT_AREA) >= min_area;
      any = any || keep[l];
    }
    if (!any) continue;
    ColourArea a;
    a.palette_index = p;
    for (int y = 0; y < roi.height; ++y) {
      const int* lab = labels.ptr<int>(y);
      const uint8_t* src = bgr.ptr<uint8_t>(y + roi.y) + 3 * roi.x;
      uint8_t* k = kept.ptr<uint8_t>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (!keep[lab[x]]) continue;
        k[x] = static_cast<uint8_t>(p);
        ++a.area;
        for (int c = 0; c < 3; ++c) a.bgr_sum[c] += src[3 * x + c];
      }
    }
    areas.push_back(a);
  }
  if (areas.empty()) {
    return Status::NotFound("colour_clusterer: no colour region of at least " +
                            std::to_string(static_cast<long long>(std::ceil(min_area))) +
                            " px (min_region_fraction of the object's " +
                            std::to_string(object_pixels) + " px)");
  }

  // The one or two largest colours (sec. 3.1.2 step 4); ties to the lower index.
  std::stable_sort(areas.begin(), areas.end(),
                   [](const ColourArea& a, const ColourArea& b) { return a.area > b.area; });
  MergeShades(params.shade_merge_tolerance, &areas);
  if (areas.size() > 1 && areas[1].area < params.second_region_min_ratio * areas[0].area) {
    areas.resize(1);
  }
  if (areas.size() > 2) areas.resize(2);
  out.mask = cv::Mat::zeros(bgr.size(), CV_8UC1);
  cv::Mat mask_roi = out.mask(roi);
  for (const ColourArea& a : areas) {
    mask_roi.setTo(255, kept == a.palette_index);
    for (int f : a.folded) mask_roi.setTo(255, kept == f);
  }
  if (!params.refit_shading_lines) {
    long long kept_area = 0;
    for (const ColourArea& a : areas) kept_area += a.area;
    for (const ColourArea& a : areas) {
      ColourDescriptor::Region r;
      r.palette_index = a.palette_index;
      r.mean = Rgb(a.bgr_sum[2], a.bgr_sum[1], a.bgr_sum[0]) / static_cast<double>(a.area);
      r.area_fraction = static_cast<double>(a.area) / kept_area;
      out.descriptor.regions.push_back(r);
    }
    return out;
  }

  std::vector<cv::Point> where;
  std::vector<cv::Vec3f> smoothed_px, raw_px;
  for (int y = 0; y < roi.height; ++y) {
    const uint8_t* m = mask_roi.ptr<uint8_t>(y);
    const uint8_t* sm = smoothed.ptr<uint8_t>(y + roi.y) + 3 * roi.x;
    const uint8_t* src = bgr.ptr<uint8_t>(y + roi.y) + 3 * roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (!m[x]) continue;
      where.emplace_back(x, y);
      smoothed_px.emplace_back(sm[3 * x], sm[3 * x + 1], sm[3 * x + 2]);
      raw_px.emplace_back(src[3 * x], src[3 * x + 1], src[3 * x + 2]);
    }
  }
  std::vector<Rgb> start;
  for (const ColourArea& a : areas) {
    start.push_back(Rgb(a.bgr_sum[2], a.bgr_sum[1], a.bgr_sum[0]) / static_cast<double>(a.area));
  }
  std::vector<uint8_t> assigned;
  const std::vector<ShadingLine> lines =
      RefitShadingLines(smoothed_px, raw_px, start, params.shade_merge_tolerance,
                        params.second_region_min_ratio, &assigned);
  long long kept_area = 0;
  for (const ShadingLine& l : lines) kept_area += l.count;
  for (const ShadingLine& l : lines) {
    ColourDescriptor::Region r;
    r.mean = l.mean;
    r.palette_index = palette.Assign(l.mean);
    r.area_fraction = static_cast<double>(l.count) / kept_area;
    out.descriptor.regions.push_back(r);
  }
  for (size_t i = 0; i < where.size(); ++i) {
    if (assigned[i] == kDropped) mask_roi.at<uint8_t>(where[i]) = 0;
  }
  return out;
}

}  // namespace

Status ColourClusterer::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(
      internal::CheckMedianAperture(median_blur_px, "colour_clusterer.median_blur_px"));
  if (!(min_region_fraction >= 0 && min_region_fraction < 1)) {
    return FieldError("min_region_fraction", "must be in [0, 1)", min_region_fraction);
  }
  if (!(shade_merge_tolerance >= 0 && std::isfinite(shade_merge_tolerance))) {
    return FieldError("shade_merge_tolerance", "must be finite and >= 0 (0: off)",
                      shade_merge_tolerance);
  }
  if (!(second_region_min_ratio >= 0 && second_region_min_ratio <= 1)) {
    return FieldError("second_region_min_ratio", "must be in [0, 1]", second_region_min_ratio);
  }
  return Status::Ok();
}

Result<ColourClustering> ColourClusterer::Cluster(const cv::Mat& bgr,
                                                  const cv::Mat& object_mask) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(internal::CheckBgrImage(bgr, "colour_clusterer"));
  if (!object_mask.empty() && (object_mask.type() != CV_8UC1 || object_mask.size() != bgr.size())) {
    return Status::InvalidArgument(
        "colour_clusterer: object mask must be CV_8UC1 of the image's size " +
        std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", got " +
        cv::typeToString(object_mask.type()) + " " + std::to_string(object_mask.cols) + "x" +
        std::to_string(object_mask.rows));
  }
  try {
    return ClusterChecked(params_, palette_, bgr, object_mask);
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("colour_clusterer: OpenCV: ") + e.what());
  } catch (const std::exception& e) {
    return Status::Internal(std::string("colour_clusterer: ") + e.what());
  }
}

}  // namespace silhouette
