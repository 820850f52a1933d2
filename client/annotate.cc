#include "client/annotate.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "proto/convert.h"

namespace silhouette {
namespace {

std::vector<cv::Point> ToPoints(const google::protobuf::RepeatedPtrField<v1::Point2i>& in) {
  std::vector<cv::Point> out;
  out.reserve(in.size());
  for (const auto& p : in) out.emplace_back(p.x(), p.y());
  return out;
}

}  // namespace

Status WriteAnnotatedImage(const v1::RecognizeScanResponse& response, int view_index,
                           const std::string& path) {
  const v1::ViewImage* view = nullptr;
  for (const auto& v : response.views()) {
    if (v.view_index() == view_index) view = &v;
  }
  if (view == nullptr)
    return Status::InvalidArgument("response has no range image for view " +
                                   std::to_string(view_index));
  SILHOUETTE_ASSIGN_OR_RETURN(cv::Mat1b gray,
                              GrayImageFromProto(view->range_image(), "views.range_image"));
  cv::Mat colour;
  cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
  std::vector<std::vector<cv::Point>> all;
  for (const auto& c : view->contours()) all.push_back(ToPoints(c.points()));
  cv::drawContours(colour, all, -1, cv::Scalar(255, 128, 0), 1);
  for (const auto& d : response.detections()) {
    if (d.view_index() != view_index) continue;
    std::vector<std::vector<cv::Point>> one{ToPoints(d.contour())};
    cv::drawContours(colour, one, -1, cv::Scalar(0, 220, 0), 2);
    char label[160];
    std::snprintf(label, sizeof label, "%s %.2f", d.class_name().c_str(),
                  d.score() - d.threshold());
    cv::putText(colour, label, cv::Point(d.bbox().x(), std::max(12, d.bbox().y() - 4)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  try {
    if (!cv::imwrite(path, colour))
      return Status::InvalidArgument(path + ": could not write image");
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace silhouette
