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
  std::stable_sort(out.begin(), out.end(),
                   [](const Contour& a, const Contour& b) { return a.area_px > b.area_px; });
  return out;
}

}  // namespace silhouette
