// The node's pieces without a roscore: the packing of ROS messages into the wire types
// (the bytes the server gets), the replies as Detection3DArray and markers, the
// drop-oldest queue and the seq-gap count.
#include "client/ros/ros_wire.h"

#include <gtest/gtest.h>

#include <thread>

#include "client/ros/detection_messages.h"
#include "client/ros/drop_oldest_queue.h"
#include "client/ros/sequence_gaps.h"
#include "silhouette/stereo/stereo_calibration.h"

namespace silhouette {
namespace {

sensor_msgs::PointCloud2 TwoByThreeCloud() {
  sensor_msgs::PointCloud2 c;
  c.header.frame_id = "os1";
  c.height = 2;
  c.width = 3;
  const char* names[] = {"x", "y", "z", "intensity"};
  for (uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.point_step = 16;
  c.row_step = 48;
  c.is_dense = false;
  for (int i = 0; i < 96; ++i) c.data.push_back(static_cast<uint8_t>(i * 7));
  return c;
}

TEST(RosWireTest, CloudIsCopiedFieldForField) {
  const sensor_msgs::PointCloud2 ros = TwoByThreeCloud();
  v1::PointCloud wire;
  wire.mutable_sensor_pose()->mutable_position()->set_x(5);  // cleared: the node sends none
  PointCloudFromRos(ros, &wire);
  EXPECT_EQ(wire.height(), 2u);
  EXPECT_EQ(wire.width(), 3u);
  ASSERT_EQ(wire.fields_size(), 4);
  EXPECT_EQ(wire.fields(3).name(), "intensity");
  EXPECT_EQ(wire.fields(3).offset(), 12u);
  EXPECT_EQ(wire.fields(3).datatype(), v1::PointField::FLOAT32);
  EXPECT_EQ(wire.fields(3).count(), 1u);
  EXPECT_EQ(wire.point_step(), 16u);
  EXPECT_EQ(wire.row_step(), 48u);
  EXPECT_FALSE(wire.is_bigendian());
  EXPECT_FALSE(wire.is_dense());
  EXPECT_EQ(wire.frame_id(), "os1");
  EXPECT_FALSE(wire.has_sensor_pose());
  EXPECT_EQ(wire.data(), std::string(ros.data.begin(), ros.data.end()));
}

TEST(RosWireTest, DataTypesKeepTheirNumbers) {
  for (uint8_t t = sensor_msgs::PointField::INT8; t <= sensor_msgs::PointField::FLOAT64; ++t) {
    sensor_msgs::PointCloud2 ros = TwoByThreeCloud();
    ros.fields[0].datatype = t;
    v1::PointCloud wire;
    PointCloudFromRos(ros, &wire);
    EXPECT_EQ(static_cast<int>(wire.fields(0).datatype()), t);
  }
}

sensor_msgs::CameraInfo Info(bool right) {
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  const double fx = 525.25, b = 0.12;
  info.P = {fx, 0, 319.5, right ? -fx * b : 0, 0, 524.75, 239.5, 0, 0, 0, 1, 0};
  return info;
}

TEST(RosWireTest, CameraInfosReadBackAsTheRig) {
  Result<StereoCalibration> rig =
      ParseRosCameraInfoPair(CameraInfoYaml(Info(false)), CameraInfoYaml(Info(true)));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_DOUBLE_EQ(rig->fx, 525.25);
  EXPECT_DOUBLE_EQ(rig->fy, 524.75);
  EXPECT_DOUBLE_EQ(rig->cx, 319.5);
  EXPECT_DOUBLE_EQ(rig->cy, 239.5);
  EXPECT_NEAR(rig->baseline_m, 0.12, 1e-12);
  EXPECT_EQ(rig->width, 640);
  EXPECT_EQ(rig->height, 480);
}

TEST(RosWireTest, StereoPairCarriesRawPixelsAndBothInfos) {
  sensor_msgs::Image left;
  left.width = 2;
  left.height = 1;
  left.encoding = "rgb8";
  left.step = 6;
  left.data = {1, 2, 3, 4, 5, 6};
  sensor_msgs::Image right = left;
  right.encoding = "bgr8";
  v1::StereoPair pair;
  StereoPairFromRos(left, right, Info(false), Info(true), &pair);
  ASSERT_TRUE(pair.left().has_raw());
  EXPECT_EQ(pair.left().raw().encoding(), "rgb8");
  EXPECT_EQ(pair.right().raw().encoding(), "bgr8");
  EXPECT_EQ(pair.left().raw().step(), 6u);
  EXPECT_EQ(pair.left().raw().data(), std::string("\x01\x02\x03\x04\x05\x06", 6));
  EXPECT_EQ(pair.calibration().ros_camera_info().left_yaml(), CameraInfoYaml(Info(false)));
  EXPECT_EQ(pair.calibration().ros_camera_info().right_yaml(), CameraInfoYaml(Info(true)));
}

TEST(DetectionMessagesTest, ScanDetectionsKeepOrderScoresAndBoxes) {
  v1::RecognizeScanResponse resp;
  for (int i = 0; i < 2; ++i) {
    v1::Detection* d = resp.add_detections();
    d->set_class_name(i == 0 ? "person" : "chair");
    d->set_score(1.5 - i);
    d->set_threshold(0.25);
    d->set_model_version(3 + i);
    d->mutable_centroid()->set_x(2 + i);
    d->mutable_centroid()->set_y(-1);
    d->mutable_centroid()->set_z(0.5);
    d->mutable_extent()->set_x(0.4);
    d->mutable_extent()->set_y(0.5);
    d->mutable_extent()->set_z(1.7);
    d->set_num_points(321);
  }
  std_msgs::Header header;
  header.frame_id = "laser";
  header.stamp = ros::Time(12, 34);
  const silhouette_msgs::Detection3DArray out = ScanDetectionsToRos(resp, header);
  EXPECT_EQ(out.header.frame_id, "laser");
  EXPECT_EQ(out.header.stamp, ros::Time(12, 34));
  ASSERT_EQ(out.detections.size(), 2u);
  const silhouette_msgs::Detection3D& chair = out.detections[1];
  EXPECT_EQ(chair.header.frame_id, "laser");
  EXPECT_EQ(chair.results[0].class_id, "chair");
  EXPECT_DOUBLE_EQ(chair.results[0].score, 0.5);
  EXPECT_DOUBLE_EQ(chair.results[0].margin, 0.25);
  EXPECT_EQ(chair.results[0].model_version, 4);
  EXPECT_DOUBLE_EQ(chair.bbox.center.position.x, 3);
  EXPECT_DOUBLE_EQ(chair.bbox.center.orientation.w, 1);
  EXPECT_DOUBLE_EQ(chair.bbox.size.z, 1.7);
  EXPECT_EQ(chair.num_points, 321u);

  const visualization_msgs::MarkerArray markers = DetectionMarkers(out, "silhouette/scan");
  ASSERT_EQ(markers.markers.size(), 5u);
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_EQ(markers.markers[3].type, visualization_msgs::Marker::CUBE);
  EXPECT_EQ(markers.markers[3].id, 2);
  EXPECT_DOUBLE_EQ(markers.markers[3].scale.y, 0.5);
  EXPECT_EQ(markers.markers[4].text, "chair +0.25");
  // A class keeps its colour; the two differ.
  EXPECT_EQ(markers.markers[1].color, DetectionMarkers(out, "x").markers[1].color);
  EXPECT_NE(markers.markers[1].color, markers.markers[3].color);
}

TEST(DetectionMessagesTest, StereoBoxIsTheImageBoxAtTheMatchesMedianDepth) {
  v1::RecognizeStereoResponse resp;
  resp.set_class_name("mug");
  v1::StereoCandidate* other = resp.add_candidates();
  other->set_class_name("kettle");
  other->set_score(9);
  v1::StereoCandidate* mug = resp.add_candidates();
  mug->set_class_name("mug");
  mug->set_score(0.75);
  for (double z : {1.9, 2.0, 2.1}) resp.add_matches()->mutable_point()->set_z(z);
  resp.mutable_bbox()->set_x(300);  // 300..400 x 200..250
  resp.mutable_bbox()->set_y(200);
  resp.mutable_bbox()->set_width(100);
  resp.mutable_bbox()->set_height(50);
  sensor_msgs::CameraInfo info;
  info.P = {500, 0, 320, 0, 0, 400, 240, 0, 0, 0, 1, 0};
  std_msgs::Header header;
  header.frame_id = "left_optical";
  const silhouette_msgs::Detection3DArray out = StereoDetectionsToRos(resp, header, info);
  ASSERT_EQ(out.detections.size(), 1u);
  const silhouette_msgs::Detection3D& d = out.detections[0];
  EXPECT_EQ(d.results[0].class_id, "mug");
  EXPECT_DOUBLE_EQ(d.results[0].score, 0.75);
  EXPECT_EQ(d.num_points, 3u);
  EXPECT_DOUBLE_EQ(d.bbox.center.position.z, 2.0);
  EXPECT_DOUBLE_EQ(d.bbox.center.position.x, (350 - 320) * 2.0 / 500);
  EXPECT_DOUBLE_EQ(d.bbox.center.position.y, (225 - 240) * 2.0 / 400);
  EXPECT_DOUBLE_EQ(d.bbox.size.x, 100 * 2.0 / 500);
  EXPECT_DOUBLE_EQ(d.bbox.size.y, 50 * 2.0 / 400);
  EXPECT_NEAR(d.bbox.size.z, 0.2, 1e-12);
  EXPECT_EQ(DetectionMarkers(out, "s").markers[2].text, "mug 0.75");

  resp.set_class_name("");  // nothing accepted: no detection
  EXPECT_TRUE(StereoDetectionsToRos(resp, header, info).detections.empty());
}

TEST(DropOldestQueueTest, FullQueueDropsTheOldestAndSaysSo) {
  DropOldestQueue<int> q(2);
  EXPECT_FALSE(q.Push(1));
  EXPECT_FALSE(q.Push(2));
  EXPECT_TRUE(q.Push(3));  // 1 goes
  EXPECT_TRUE(q.Push(4));  // 2 goes
  EXPECT_EQ(q.Pop(), 3);
  EXPECT_EQ(q.Pop(), 4);
  EXPECT_EQ(DropOldestQueue<int>(0).capacity(), 1u);
}

TEST(DropOldestQueueTest, CloseWakesAWaitingPop) {
  DropOldestQueue<int> q(1);
  std::optional<int> got = 7;
  std::thread waiter([&] { got = q.Pop(); });
  q.Close();
  waiter.join();
  EXPECT_FALSE(got.has_value());
  EXPECT_TRUE(q.Push(1));  // refused after Close
  EXPECT_FALSE(q.Pop().has_value());
}

TEST(SequenceGapsTest, CountsJumpsPerPublisherNotRestarts) {
  SequenceGaps gaps;
  EXPECT_EQ(gaps.Lost("/a", 10), 0u);
  EXPECT_EQ(gaps.Lost("/a", 11), 0u);
  EXPECT_EQ(gaps.Lost("/a", 15), 3u);
  EXPECT_EQ(gaps.Lost("/b", 100), 0u);  // another publisher, its own numbering
  EXPECT_EQ(gaps.Lost("/a", 0), 0u);    // /a restarted
  EXPECT_EQ(gaps.Lost("/a", 2), 1u);
  EXPECT_EQ(gaps.Lost("/b", 101), 0u);
}

}  // namespace
}  // namespace silhouette
