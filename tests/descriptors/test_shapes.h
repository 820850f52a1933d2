// Contours for the descriptor and classifier tests: analytic shapes and real
// silhouettes from the shared Kimia-99 set (read in place, never copied).
#pragma once

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace silhouette::testing {

// r(t) = radius (1 + amplitude cos(arms t)), `points` samples. Concave between the arms
// when amplitude > 1 / (1 + arms^2) (the polar curvature r^2 + 2r'^2 - r r'' turns
// negative at the arms' roots).
inline std::vector<cv::Point2f> Star(int arms, double amplitude, int points, double radius = 50.0,
                                     double noise = 0.0, std::mt19937_64* rng = nullptr) {
  std::normal_distribution<double> jitter(0.0, 1.0);
  std::vector<cv::Point2f> out;
  for (int i = 0; i < points; ++i) {
    const double t = 2.0 * std::numbers::pi * i / points;
    double r = radius * (1.0 + amplitude * std::cos(arms * t));
    if (rng != nullptr && noise > 0) r += noise * jitter(*rng);
    out.emplace_back(static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t)));
  }
  return out;
}

inline std::vector<cv::Point2f> Ellipse(double a, double b, int points, double noise = 0.0,
                                        std::mt19937_64* rng = nullptr) {
  std::normal_distribution<double> jitter(0.0, 1.0);
  std::vector<cv::Point2f> out;
  for (int i = 0; i < points; ++i) {
    const double t = 2.0 * std::numbers::pi * i / points;
    double dx = 0, dy = 0;
    if (rng != nullptr && noise > 0) {
      dx = noise * jitter(*rng);
      dy = noise * jitter(*rng);
    }
    out.emplace_back(static_cast<float>(a * std::cos(t) + dx),
                     static_cast<float>(b * std::sin(t) + dy));
  }
  return out;
}

// Rotation (degrees), scale and translation of every point.
inline std::vector<cv::Point2f> Transformed(std::vector<cv::Point2f> c, double degrees,
                                            double scale, cv::Point2d shift) {
  const double r = degrees * std::numbers::pi / 180.0;
  for (cv::Point2f& p : c) {
    const double x = p.x, y = p.y;
    p = cv::Point2f(static_cast<float>(scale * (std::cos(r) * x - std::sin(r) * y) + shift.x),
                    static_cast<float>(scale * (std::sin(r) * x + std::cos(r) * y) + shift.y));
  }
  return c;
}

// The outer contour (OpenCV border following, every border pixel) of the largest blob.
inline std::vector<cv::Point2f> LargestContour(const cv::Mat& binary) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  size_t best = 0;
  for (size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() > contours[best].size()) best = i;
  }
  if (contours.empty()) return {};
  return std::vector<cv::Point2f>(contours[best].begin(), contours[best].end());
}

// Kimia-99 silhouette `index` (1..11) of class `cls` (1..9); empty when unreadable.
inline std::vector<cv::Point2f> KimiaContour(int cls, int index) {
  const std::string path = std::string(SILHOUETTE_SHARED_DATA) + "/kimia99/trainimage" +
                           std::to_string(cls) + "_" + std::to_string(index) + ".png";
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) return {};
  return LargestContour(image > 127);
}

// A filled polygon rasterised at `scale` and traced back: a pixel contour as the
// detector produces them.
inline std::vector<cv::Point2f> Rasterised(const std::vector<cv::Point2f>& polygon, double scale) {
  std::vector<cv::Point> pts;
  for (const cv::Point2f& p : polygon) {
    pts.emplace_back(static_cast<int>(std::lround(p.x * scale)),
                     static_cast<int>(std::lround(p.y * scale)));
  }
  const cv::Rect box = cv::boundingRect(pts);
  cv::Mat1b mask = cv::Mat1b::zeros(box.height + 20, box.width + 20);
  for (cv::Point& p : pts) p -= box.tl() - cv::Point(10, 10);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255));
  return LargestContour(mask);
}

}  // namespace silhouette::testing
