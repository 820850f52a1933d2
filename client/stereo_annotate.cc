#include "client/stereo_annotate.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "proto/convert.h"

namespace silhouette {
namespace {

// Distinct colours for neighbouring matches (hue steps of ~40 deg).
cv::Scalar MatchColour(int i) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((i * 23) % 180, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

Status WriteStereoAnnotation(const cv::Mat& left, const cv::Mat& right,
                             const v1::RecognizeStereoResponse& response, const std::string& path) {
  if (left.type() != CV_8UC3 || right.type() != CV_8UC3 || left.size() != right.size()) {
    return Status::InvalidArgument("annotation needs two BGR images of one size");
  }
  cv::Mat canvas;
  cv::hconcat(left, right, canvas);
  const int shift = left.cols;
  if (response.has_mask()) {
    SILHOUETTE_ASSIGN_OR_RETURN(cv::Mat1b mask, GrayImageFromProto(response.mask(), "mask"));
    if (mask.size() != left.size()) {
      return Status::InvalidArgument("mask: " + std::to_string(mask.cols) + "x" +
                                     std::to_string(mask.rows) + ", not the left image's size");
    }
    std::vector<std::vector<cv::Point>> outlines;
    cv::findContours(mask, outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(canvas, outlines, -1, cv::Scalar(0, 220, 0), 2, cv::LINE_AA);
  }
  const v1::BoundingBox2D& b = response.bbox();
  if (b.width() > 0 && b.height() > 0) {
    cv::rectangle(canvas, cv::Rect(b.x(), b.y(), b.width(), b.height()), cv::Scalar(0, 220, 255),
                  1);
  }
  for (int i = 0; i < response.matches_size(); ++i) {
    const v1::CurveFeatureMatch& m = response.matches(i);
    const cv::Point l(m.left().x(), m.left().y()), r(m.right().x() + shift, m.right().y());
    const cv::Scalar colour = MatchColour(i);
    cv::line(canvas, l, r, colour, 1, cv::LINE_AA);
    cv::circle(canvas, l, 4, colour, 2, cv::LINE_AA);
    cv::circle(canvas, r, 4, colour, 2, cv::LINE_AA);
  }
  char label[200];
  if (response.class_name().empty()) {
    std::snprintf(label, sizeof label,
                  "no class accepted; silhouette scale %.3f m, D %.3f m, %d matches",
                  response.silhouette_scale_m(), response.scale_m(), response.matches_size());
  } else {
    std::snprintf(label, sizeof label, "%s: silhouette scale %.3f m, D %.3f m, %d matches",
                  response.class_name().c_str(), response.silhouette_scale_m(), response.scale_m(),
                  response.matches_size());
  }
  cv::rectangle(canvas, cv::Rect(0, 0, canvas.cols, 22), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(canvas, label, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, canvas))
      return Status::InvalidArgument(path + ": could not write image");
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace silhouette
