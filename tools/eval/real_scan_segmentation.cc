#include "tools/eval/real_scan_segmentation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette::eval {
namespace {

// Distinct colours for neighbouring contours (golden-ratio hue steps).
cv::Vec3b ContourColour(int i) {
  const int hue = static_cast<int>(std::fmod(i * 0.618034, 1.0) * 180.0);
  cv::Mat3b hsv(1, 1, cv::Vec3b(static_cast<uchar>(hue), 220, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr(0, 0);
}

// The scan grid, row 0 (lowest elevation) at the bottom, coloured by label.
cv::Mat3b LabelPanel(const Scan& scan, const LabelGrid& labels) {
  float far = 0;
  for (int i = 0; i < scan.size(); ++i) {
    if (scan.IsValid(i)) far = std::max(far, scan.points[static_cast<size_t>(i)].norm());
  }
  cv::Mat3b panel(scan.height, scan.width, cv::Vec3b(0, 0, 0));
  for (int row = 0; row < scan.height; ++row) {
    for (int col = 0; col < scan.width; ++col) {
      const size_t i = static_cast<size_t>(row) * scan.width + col;
      if (!scan.IsValid(static_cast<int>(i))) continue;
      const uchar g = static_cast<uchar>(255 - 200 * scan.points[i].norm() / std::max(far, 1e-3f));
      cv::Vec3b c(g, g, g);
      if (labels[i] == PointLabel::kFloor) c = cv::Vec3b(0, g, 0);
      if (labels[i] == PointLabel::kCeiling) c = cv::Vec3b(g, 0, 0);
      if (labels[i] == PointLabel::kWall) c = cv::Vec3b(0, g / 2, g);  // orange
      panel(scan.height - 1 - row, col) = c;
    }
  }
  return panel;
}

cv::Mat3b Picture(const Scan& scan, const LabelGrid& labels, const ViewSegmentation& view) {
  const RangeImage& image = view.image;
  cv::Mat3b grid = LabelPanel(scan, labels);
  const double s = static_cast<double>(image.gray.cols) / grid.cols;
  cv::resize(grid, grid, cv::Size(image.gray.cols, std::max(1, static_cast<int>(grid.rows * s))), 0,
             0, cv::INTER_NEAREST);
  cv::Mat3b range, binary, contours;
  cv::cvtColor(image.gray, range, cv::COLOR_GRAY2BGR);
  cv::cvtColor(view.binary, binary, cv::COLOR_GRAY2BGR);
  contours = range.clone();
  for (size_t i = 0; i < view.contours.size(); ++i) {
    const cv::Vec3b c = ContourColour(static_cast<int>(i));
    cv::drawContours(contours, std::vector<std::vector<cv::Point>>{view.contours[i].points}, 0,
                     cv::Scalar(c[0], c[1], c[2]), 2);
  }
  const cv::Mat3b gap(4, image.gray.cols, cv::Vec3b(60, 60, 60));
  cv::Mat3b out;
  cv::vconcat(std::vector<cv::Mat>{grid, gap, range, gap, binary, gap, contours}, out);
  return out;
}

}  // namespace

Result<RealScanSegmentation> SegmentRealScan(const std::string& path,
                                             const Segmenter::Params& params, bool optical_frame) {
  const std::string name = std::filesystem::path(path).filename().string();
  Result<Scan> scan = ReadScanFile(path);
  if (!scan.ok()) return scan.status().WithPrefix(name);
  if (optical_frame) *scan = ConvertOpticalToRep103(std::move(scan).value());
  const Segmenter segmenter(params);
  RealScanSegmentation out;
  out.name = name;
  out.width = scan->width;
  out.height = scan->height;
  out.valid_points = scan->CountValid();
  Result<LabelGrid> labels = segmenter.Label(*scan, &out.times);
  if (!labels.ok()) return labels.status().WithPrefix(name);
  for (PointLabel l : *labels) {
    out.floor_points += l == PointLabel::kFloor;
    out.ceiling_points += l == PointLabel::kCeiling;
    out.wall_points += l == PointLabel::kWall;
    out.object_points += l == PointLabel::kObject;
  }
  Result<ViewSegmentation> view =
      segmenter.SegmentView(*scan, *labels, Eigen::Isometry3d::Identity(), &out.times);
  if (!view.ok()) return view.status().WithPrefix(name);
  out.image_size = view->image.gray.size();
  out.contours = static_cast<int>(view->contours.size());
  out.picture = Picture(*scan, *labels, *view);
  return out;
}

std::string SegmentationTable(const std::vector<RealScanSegmentation>& rows) {
  std::string s =
      "| scan | grid | valid points | floor % | ceiling % | wall % | range image | contours | "
      "labelling ms | rendering ms | binarisation ms | contours ms |\n"
      "|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|\n";
  char line[512];
  for (const RealScanSegmentation& r : rows) {
    const double valid = std::max(1, r.valid_points);
    std::snprintf(
        line, sizeof(line),
        "| %s | %d x %d | %d | %.1f | %.1f | %.1f | %d x %d | %d | %.2f | %.2f | %.2f | %.2f |\n",
        r.name.c_str(), r.width, r.height, r.valid_points, 100.0 * r.floor_points / valid,
        100.0 * r.ceiling_points / valid, 100.0 * r.wall_points / valid, r.image_size.width,
        r.image_size.height, r.contours, r.times.Get(kStageLabelling), r.times.Get(kStageRendering),
        r.times.Get(kStageBinarisation), r.times.Get(kStageContours));
    s += line;
  }
  return s;
}

}  // namespace silhouette::eval
