#include "tests/testing/stereo_fixtures.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

namespace silhouette::testing {

namespace {

// The largest distance between two corners of a polygon.
double CornerScale(const std::vector<cv::Point2d>& outline_m) {
  double scale = 0;
  for (size_t i = 0; i < outline_m.size(); ++i) {
    for (size_t j = i + 1; j < outline_m.size(); ++j) {
      scale = std::max(scale, cv::norm(outline_m[i] - outline_m[j]));
    }
  }
  return scale;
}

// Brightness in 4 px cells of 0.6-1.2, for a view up to `extra` px further right.
cv::Mat ShadeCells(cv::Size size, int extra, uint64_t seed) {
  cv::Mat cells(size.height / 4 + 1, (size.width + extra) / 4 + 1, CV_32F);
  cv::RNG rng(seed);
  rng.fill(cells, cv::RNG::UNIFORM, 0.6, 1.2);
  cv::Mat shade;
  cv::resize(cells, shade, cv::Size(cells.cols * 4, cells.rows * 4), 0, 0, cv::INTER_NEAREST);
  return shade;
}

cv::Vec3b Shaded(const cv::Scalar& bgr, float gain) {
  return cv::Vec3b(cv::saturate_cast<uchar>(bgr[0] * gain), cv::saturate_cast<uchar>(bgr[1] * gain),
                   cv::saturate_cast<uchar>(bgr[2] * gain));
}

}  // namespace

StereoCalibration DrawnRig() {
  StereoCalibration c;
  c.fx = c.fy = kRigFx;
  c.cx = 320;
  c.cy = 240;
  c.baseline_m = kRigBaselineM;
  c.width = 640;
  c.height = 480;
  return c;
}

DrawnStereoScene DrawStereoScene(const std::vector<cv::Point2d>& outline_m, double z_m,
                                 const cv::Scalar& bgr, uint64_t seed, double gain,
                                 int right_row_shift) {
  DrawnStereoScene s;
  s.pair.calibration = DrawnRig();
  const double d = kRigFx * kRigBaselineM / z_m;
  auto background = [&](cv::Mat& img) {
    img = cv::Mat(480, 640, CV_8UC3, cv::Scalar(180, 180, 180));
    std::mt19937_64 r(seed);  // the same clutter in both views (far: no disparity)
    std::uniform_int_distribution<int> xx(0, 600), yy(0, 440), ww(10, 60);
    const cv::Scalar clutter[] = {{200, 40, 40}, {40, 160, 40}, {30, 200, 220}};
    for (int i = 0; i < 12; ++i) {
      cv::rectangle(img, cv::Rect(xx(r), yy(r), ww(r), ww(r)), clutter[i % 3], cv::FILLED);
    }
  };
  background(s.pair.left);
  background(s.pair.right);
  std::vector<cv::Point> left, right;
  for (const cv::Point2d& p : outline_m) {
    const double u = 320 + kRigFx * p.x / z_m, v = 240 + kRigFx * p.y / z_m;
    left.emplace_back(cvRound(u), cvRound(v));
    right.emplace_back(cvRound(u - d), cvRound(v));
  }
  const cv::Scalar shaded = bgr * gain;
  cv::fillPoly(s.pair.left, std::vector<std::vector<cv::Point>>{left}, shaded);
  cv::fillPoly(s.pair.right, std::vector<std::vector<cv::Point>>{right}, shaded);
  if (right_row_shift != 0) {
    // An unrectified rig: the whole right view lower, the clutter with the object.
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 0, 0, 1, right_row_shift);
    cv::warpAffine(s.pair.right, s.pair.right, shift, s.pair.right.size(), cv::INTER_NEAREST,
                   cv::BORDER_REPLICATE);
  }
  s.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::fillPoly(s.mask, std::vector<std::vector<cv::Point>>{left}, cv::Scalar(255));
  s.true_scale = CornerScale(outline_m);
  return s;
}

double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

DrawnStereoScene TexturedWallScene(const std::vector<cv::Point2d>& outline_m, double object_z_m,
                                   double wall_z_m, const cv::Scalar& bgr, uint64_t seed) {
  const cv::Size size(640, 480);
  const int wall_d = cvRound(kRigFx * kRigBaselineM / wall_z_m);
  const double object_d = kRigFx * kRigBaselineM / object_z_m;
  const bool on_wall = object_z_m == wall_z_m;
  const cv::Mat shade = ShadeCells(size, wall_d, seed);
  DrawnStereoScene s;
  s.pair.calibration = DrawnRig();
  std::vector<cv::Point> left, right;
  for (const cv::Point2d& p : outline_m) {
    const double u = 320 + kRigFx * p.x / object_z_m, v = 240 + kRigFx * p.y / object_z_m;
    left.emplace_back(cvRound(u), cvRound(v));
    right.emplace_back(cvRound(u) - (on_wall ? wall_d : cvRound(object_d)), cvRound(v));
  }
  s.mask = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(s.mask, std::vector<std::vector<cv::Point>>{left}, cv::Scalar(255));
  cv::Mat right_mask = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(right_mask, std::vector<std::vector<cv::Point>>{right}, cv::Scalar(255));
  const cv::Scalar grey(150, 150, 150);
  // A wall point at x in the left view is at x - wall_d in the right.
  const auto wall = [&](const cv::Mat& poster, int shift) {
    cv::Mat3b w(size);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const bool painted = on_wall && poster.at<uchar>(y, x);
        w(y, x) = Shaded(painted ? bgr : grey, shade.at<float>(y, x + shift));
      }
    }
    return cv::Mat(w);
  };
  s.pair.left = wall(s.mask, 0);
  s.pair.right = wall(right_mask, wall_d);
  if (!on_wall) {
    cv::fillPoly(s.pair.left, std::vector<std::vector<cv::Point>>{left}, bgr);
    cv::fillPoly(s.pair.right, std::vector<std::vector<cv::Point>>{right}, bgr);
  }
  s.true_scale = CornerScale(outline_m);
  return s;
}

WallScene WallAndBox() {
  const cv::Size size(640, 480);
  const cv::Mat shade = ShadeCells(size, kWallDisparity, 3);
  const cv::Scalar red(30, 30, 200);
  const auto wall = [&](int x0) {
    cv::Mat3b w(size);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) w(y, x) = Shaded(red, shade.at<float>(y, x + x0));
    }
    return cv::Mat(w);
  };
  WallScene s;
  s.left = wall(0);  // a wall point at x in the left is at x - d in the right
  s.right = wall(kWallDisparity);
  const cv::Rect box(300, 180, 90, 140);
  const cv::Scalar box_red(27, 27, 180);
  s.left_box = cv::Mat::zeros(size, CV_8UC1);
  s.left_box(box).setTo(255);
  s.left.setTo(box_red, s.left_box);
  s.right(box - cv::Point(kBoxDisparity, 0)).setTo(box_red);
  s.region = cv::Mat::zeros(size, CV_8UC1);
  s.region(cv::Rect(120, 60, 400, 300)).setTo(255);
  return s;
}

std::vector<cv::Point2d> SquareOutline(double side_m) {
  const double h = side_m / 2;
  return {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
}

std::vector<cv::Point2d> LShapeOutline(double diagonal_m) {
  const double a = diagonal_m / std::sqrt(2.0) / 2;
  return {{-a, -a}, {0, -a}, {0, 0}, {a, 0}, {a, a}, {-a, a}};
}

std::string OpenCvRigYaml(const StereoCalibration& rig) {
  cv::Matx34d p1(rig.fx, 0, rig.cx, 0, 0, rig.fy, rig.cy, 0, 0, 0, 1, 0);
  cv::Matx34d p2 = p1;
  p2(0, 3) = -rig.fx * rig.baseline_m;
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "image_width" << rig.width << "image_height" << rig.height;
  out << "P1" << cv::Mat(p1) << "P2" << cv::Mat(p2);
  return out.releaseAndGetString();
}

std::string RosCameraInfoYaml(const StereoCalibration& rig, bool right_camera) {
  std::ostringstream s;
  s.precision(17);
  const double tx = right_camera ? -rig.fx * rig.baseline_m : 0.0;
  s << "image_width: " << rig.width << "\n"
    << "image_height: " << rig.height << "\n"
    << "camera_name: drawn/" << (right_camera ? "right" : "left") << "\n"
    << "distortion_model: plumb_bob\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n"
    << "  data: [" << rig.fx << ", 0, " << rig.cx << ", " << tx << ", 0, " << rig.fy << ", "
    << rig.cy << ", 0, 0, 0, 1, 0]\n";
  return s.str();
}

}  // namespace silhouette::testing
