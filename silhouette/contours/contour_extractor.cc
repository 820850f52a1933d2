#include "silhouette/contours/contour_extractor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

namespace silhouette {

Status ContourExtractor::Params::Validate() const {
  if (!(std::isfinite(min_area_px) && min_area_px >= 0)) {
    std::ostringstream s;
    s << "min_area_px: must be finite and >= 0, got " << min_area_px;
    return Status::InvalidArgument(s.str());
  }
  if (min_points < 1) {
    return Status::InvalidArgument("min_points: must be >= 1, got " + std::to_string(min_points));
  }
  return Status::Ok();
}

ContourExtractor::Params ContourExtractor::Params::Scaled(double factor) const {
  Params p = *this;
  p.min_area_px = min_area_px * factor * factor;
  return p;
}

namespace {

void SortByDecreasingArea(std::vector<Contour>& contours) {
  std::stable_sort(contours.begin(), contours.end(),
                   [](const Contour& a, const Contour& b) { return a.area_px > b.area_px; });
}

}  // namespace

Result<std::vector<Contour>> ContourExtractor::Extract(const cv::Mat1b& binary) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (binary.empty()) return Status::InvalidArgument("binary: empty");
  std::vector<Contour> out;
  try {
    // RETR_CCOMP builds a two-level hierarchy: every outer border at the top (parent
    // -1), every hole border below its region. A region lying in a hole of another is
    // again an outer border, so it is at the top level too. CHAIN_APPROX_NONE keeps every
    // border pixel: the descriptors resample the full curve.
    std::vector<std::vector<cv::Point>> borders;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(binary, borders, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
    for (size_t i = 0; i < borders.size(); ++i) {
      if (hierarchy[i][3] != -1) continue;  // a hole
      if (static_cast<int>(borders[i].size()) < params_.min_points) continue;
      const double area = cv::contourArea(borders[i]);
      if (area < params_.min_area_px) continue;
      Contour c;
      c.area_px = area;
      c.bbox = cv::boundingRect(borders[i]);
      c.points = std::move(borders[i]);
      out.push_back(std::move(c));
    }
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("ContourExtractor::Extract: ") + e.what());
  }
  SortByDecreasingArea(out);
  return out;
}

Result<std::vector<Contour>> ContourExtractor::ExtractParts(const RegionParts& parts) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (parts.label.empty()) return Status::InvalidArgument("parts.label: empty");
  if (parts.count < 0) return Status::InvalidArgument("parts.count: must be >= 0");
  // Pixel count and bounding box of each part, in one pass.
  std::vector<int> pixels(parts.count + 1, 0);
  std::vector<cv::Rect> box(parts.count + 1);
  for (int r = 0; r < parts.label.rows; ++r) {
    for (int c = 0; c < parts.label.cols; ++c) {
      const int k = parts.label(r, c);
      if (k == 0) continue;
      if (k < 0 || k > parts.count) {
        return Status::InvalidArgument("parts.label: " + std::to_string(k) +
                                       " outside [0, count = " + std::to_string(parts.count) + "]");
      }
      box[k] = pixels[k]++ == 0 ? cv::Rect(c, r, 1, 1) : (box[k] | cv::Rect(c, r, 1, 1));
    }
  }
  std::vector<Contour> out;
  try {
    for (int k = 1; k <= parts.count; ++k) {
      // The enclosed area of a border through pixel centres is below the pixel count:
      // smaller parts cannot pass min_area_px, and their mask is not built.
      if (pixels[k] < params_.min_area_px || pixels[k] == 0) continue;
      // A one-pixel frame keeps the border off the mask's edge.
      cv::Rect roi(box[k].x - 1, box[k].y - 1, box[k].width + 2, box[k].height + 2);
      roi &= cv::Rect(0, 0, parts.label.cols, parts.label.rows);
      const cv::Mat1b mask = parts.label(roi) == k;
      std::vector<std::vector<cv::Point>> borders;
      // One 8-connected part has one outer border.
      cv::findContours(mask, borders, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, roi.tl());
      for (std::vector<cv::Point>& border : borders) {
        if (static_cast<int>(border.size()) < params_.min_points) continue;
        const double area = cv::contourArea(border);
        if (area < params_.min_area_px) continue;
        Contour contour;
        contour.area_px = area;
        contour.bbox = cv::boundingRect(border);
        contour.points = std::move(border);
        out.push_back(std::move(contour));
      }
    }
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("ContourExtractor::ExtractParts: ") + e.what());
  }
  SortByDecreasingArea(out);
  return out;
}

}  // namespace silhouette
