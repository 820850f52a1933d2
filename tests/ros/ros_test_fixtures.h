// What the ROS tests publish, made with the library (built as C++20) and handed over as
// wire types and OpenCV images, so the ROS side (C++17, tests/ros) includes no library
// header: the shipped sample scan, and drawn stereo pairs of a red square
// (tests/testing/stereo_fixtures.h).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "silhouette/v1/silhouette.pb.h"

namespace silhouette::testing {

// samples/person_scene.pcd (361 x 500, one person) as the CLI packs it: FLOAT32 x y z.
// Empty (height 0) when it cannot be read; `error` says why.
v1::PointCloud SampleCloud(std::string* error);

struct RosStereoPair {
  cv::Mat left, right;  // BGR, rectified
  cv::Mat mask;         // the square over the left image
  double fx = 0, fy = 0, cx = 0, cy = 0, baseline_m = 0;
  double depth_m = 0, side_m = 0;
};

// The square of side 0.4 m at 1.6 m (`training`: the class's example) or at 1.3 m and
// dimmer (the pair to recognise), over clutter from different seeds.
RosStereoPair SquarePair(bool training);

// A stereo example of `pair` as a robot uploads it: PNG images, the mask, the rig as
// OpenCV's stereoRectify file.
v1::StereoExample StereoExampleOf(const RosStereoPair& pair);

}  // namespace silhouette::testing
