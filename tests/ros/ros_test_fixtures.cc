#include "tests/ros/ros_test_fixtures.h"

#include "proto/convert.h"
#include "proto/stereo_convert.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette::testing {

v1::PointCloud SampleCloud(std::string* error) {
  v1::PointCloud cloud;
  Result<Scan> scan =
      ReadScanFile(std::string(SILHOUETTE_SOURCE_DIR) + "/samples/person_scene.pcd");
  if (!scan.ok()) {
    *error = scan.status().ToString();
    return cloud;
  }
  ScanToProto(*scan, &cloud);
  return cloud;
}

RosStereoPair SquarePair(bool training) {
  const DrawnStereoScene s = training ? DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnRed, 5)
                                      : DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnRed, 6, 0.8);
  RosStereoPair out;
  out.left = s.pair.left;
  out.right = s.pair.right;
  out.mask = s.mask;
  const StereoCalibration& c = s.pair.calibration;
  out.fx = c.fx;
  out.fy = c.fy;
  out.cx = c.cx;
  out.cy = c.cy;
  out.baseline_m = c.baseline_m;
  out.depth_m = training ? 1.6 : 1.3;
  out.side_m = 0.4;
  return out;
}

v1::StereoExample StereoExampleOf(const RosStereoPair& pair) {
  v1::StereoExample e;
  ColorImageToProto(pair.left, e.mutable_pair()->mutable_left());
  ColorImageToProto(pair.right, e.mutable_pair()->mutable_right());
  StereoCalibration rig;
  rig.fx = pair.fx;
  rig.fy = pair.fy;
  rig.cx = pair.cx;
  rig.cy = pair.cy;
  rig.baseline_m = pair.baseline_m;
  rig.width = pair.left.cols;
  rig.height = pair.left.rows;
  e.mutable_pair()->mutable_calibration()->set_opencv_yaml(OpenCvRigYaml(rig));
  GrayImageToProto(pair.mask, e.mutable_mask());
  return e;
}

}  // namespace silhouette::testing
