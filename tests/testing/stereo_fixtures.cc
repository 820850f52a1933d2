#include "tests/testing/stereo_fixtures.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

namespace silhouette::testing {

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
  for (size_t i = 0; i < outline_m.size(); ++i) {
    for (size_t j = i + 1; j < outline_m.size(); ++j) {
      s.true_scale = std::max(s.true_scale, cv::norm(outline_m[i] - outline_m[j]));
    }
  }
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
