// silhouette_node against a real roscore (Debian's ros-core) and the real server: a
// recorded scan and a stereo pair are published as a robot publishes them, and the
// detections and markers that come back are checked against the service's own answer to
// the same bytes; a bag recorded from that publisher with `rosbag record` goes through
// the CLI. Built as C++17, with the ROS 1 headers (client/ros/CMakeLists.txt).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <signal.h>
#include <silhouette_msgs/Detection3DArray.h>
#include <silhouette_msgs/NodeStats.h>
#include <std_msgs/String.h>
#include <sys/wait.h>
#include <unistd.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/ros/ros_harness.h"
#include "tests/ros/ros_test_fixtures.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/child_process.h"

namespace silhouette {
namespace {

using testing::Collector;
using testing::Interrupt;
using testing::ReadFile;
using testing::RosCloud;
using testing::ServerProcess;
using testing::SpawnChild;

namespace fs = std::filesystem;

constexpr char kNs[] = "/silhouette_test";

sensor_msgs::Image RosImage(const cv::Mat& bgr, const ros::Time& stamp) {
  sensor_msgs::Image im;
  im.header.stamp = stamp;
  im.header.frame_id = "left_optical";
  im.width = static_cast<uint32_t>(bgr.cols);
  im.height = static_cast<uint32_t>(bgr.rows);
  im.encoding = "bgr8";
  im.step = static_cast<uint32_t>(bgr.cols * 3);
  for (int r = 0; r < bgr.rows; ++r) {
    im.data.insert(im.data.end(), bgr.ptr<uint8_t>(r), bgr.ptr<uint8_t>(r) + im.step);
  }
  return im;
}

// A rectified camera's CameraInfo as stereo_image_proc publishes it (right: P[3] =
// -fx B).
sensor_msgs::CameraInfo RosInfo(const testing::RosStereoPair& p, bool right, const ros::Time& t) {
  sensor_msgs::CameraInfo info;
  info.header.stamp = t;
  info.header.frame_id = "left_optical";
  info.width = static_cast<uint32_t>(p.left.cols);
  info.height = static_cast<uint32_t>(p.left.rows);
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {p.fx, 0, p.cx, right ? -p.fx * p.baseline_m : 0, 0, p.fy, p.cy, 0, 0, 0, 1, 0};
  return info;
}

class RosNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("silhouette_ros_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string error;
    roscore_ = testing::StartRosMaster(dir_, "silhouette_node_test", &error);
    ASSERT_GT(roscore_, 0) << error;
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();

    // A fresh store: the server imports the shipped person model.
    server_ = new ServerProcess((dir_ / "store.db").string(), {});
    ASSERT_TRUE(server_->ok()) << server_->log();
    auto models = v1::Models::NewStub(server_->Channel());
    {
      v1::CreateClassRequest create;
      create.set_name("square");
      v1::ClassInfo info;
      grpc::ClientContext ctx;
      ASSERT_TRUE(models->CreateClass(&ctx, create, &info).ok());
    }
    {
      v1::AddStereoExamplesRequest add;
      add.set_class_name("square");
      *add.add_examples() = testing::StereoExampleOf(testing::SquarePair(true));
      v1::AddStereoExamplesResponse added;
      grpc::ClientContext ctx;
      const grpc::Status s = models->AddStereoExamples(&ctx, add, &added);
      ASSERT_TRUE(s.ok()) << s.error_message();
    }
    node_ = testing::StartNode(dir_, kNs, server_->address(), /*queue_size=*/1);
    ASSERT_GT(node_, 0);
  }

  static void TearDownTestSuite() {
    Interrupt(node_);
    delete server_;
    if (spinner_ != nullptr) spinner_->stop();
    delete spinner_;
    ros::shutdown();
    Interrupt(roscore_);
    fs::remove_all(dir_);
  }

  // A publisher on `topic` (under kNs) once the node has subscribed to it.
  template <typename M>
  static ros::Publisher PublisherTo(const std::string& topic, uint32_t queue = 100) {
    ros::NodeHandle nh;
    ros::Publisher pub = nh.advertise<M>(std::string(kNs) + "/" + topic, queue);
    EXPECT_TRUE(testing::WaitForSubscriber(pub))
        << "silhouette_node did not subscribe to " << topic << ":\n"
        << ReadFile(dir_ / "node.log");
    return pub;
  }

  // The service's own answer to the cloud, asked directly.
  static v1::RecognizeScanResponse DirectAnswer(const v1::PointCloud& cloud) {
    auto recognition = v1::Recognition::NewStub(server_->Channel());
    v1::RecognizeScanRequest req;
    *req.mutable_scan() = cloud;
    v1::RecognizeScanResponse resp;
    grpc::ClientContext ctx;
    EXPECT_TRUE(recognition->RecognizeScan(&ctx, req, &resp).ok());
    return resp;
  }

  static const v1::PointCloud& Sample() {
    static const v1::PointCloud cloud = [] {
      std::string error;
      v1::PointCloud c = testing::SampleCloud(&error);
      EXPECT_GT(c.height(), 0u) << error;
      return c;
    }();
    return cloud;
  }

  // The detections are the direct answer's, in its order, as boxes in the cloud's frame.
  static void ExpectSameDetections(const silhouette_msgs::Detection3DArray& got,
                                   const v1::RecognizeScanResponse& want) {
    ASSERT_EQ(got.detections.size(), static_cast<size_t>(want.detections_size()));
    for (size_t i = 0; i < got.detections.size(); ++i) {
      const silhouette_msgs::Detection3D& d = got.detections[i];
      const v1::Detection& w = want.detections(static_cast<int>(i));
      EXPECT_EQ(d.header.stamp, got.header.stamp);
      ASSERT_EQ(d.results.size(), 1u);
      EXPECT_EQ(d.results[0].class_id, w.class_name());
      EXPECT_DOUBLE_EQ(d.results[0].score, w.score());
      EXPECT_DOUBLE_EQ(d.results[0].margin, w.score() - w.threshold());
      EXPECT_EQ(d.results[0].model_version, w.model_version());
      EXPECT_DOUBLE_EQ(d.bbox.center.position.x, w.centroid().x());
      EXPECT_DOUBLE_EQ(d.bbox.center.position.y, w.centroid().y());
      EXPECT_DOUBLE_EQ(d.bbox.center.position.z, w.centroid().z());
      EXPECT_DOUBLE_EQ(d.bbox.center.orientation.w, 1);
      EXPECT_DOUBLE_EQ(d.bbox.size.x, w.extent().x());
      EXPECT_DOUBLE_EQ(d.bbox.size.y, w.extent().y());
      EXPECT_DOUBLE_EQ(d.bbox.size.z, w.extent().z());
      EXPECT_EQ(d.num_points, static_cast<uint32_t>(w.num_points()));
    }
  }

  static inline fs::path dir_;
  static inline pid_t roscore_ = -1, node_ = -1;
  static inline ServerProcess* server_ = nullptr;
  static inline ros::AsyncSpinner* spinner_ = nullptr;
};

int CountPersons(const v1::RecognizeScanResponse& r) {
  int n = 0;
  for (const v1::Detection& d : r.detections()) n += d.class_name() == "person";
  return n;
}

// The sample scan published as PointCloud2 comes back as the service's own detections
// of it (the person), with the cloud's header, and as one box and label per detection.
TEST_F(RosNodeTest, CloudGetsTheServicesDetectionsAndMarkers) {
  const v1::RecognizeScanResponse want = DirectAnswer(Sample());
  ASSERT_EQ(CountPersons(want), 1) << want.DebugString().substr(0, 2000);
  Collector<silhouette_msgs::Detection3DArray> detections(std::string(kNs) + "/detections");
  Collector<visualization_msgs::MarkerArray> markers(std::string(kNs) + "/markers");
  ros::Publisher pub = PublisherTo<sensor_msgs::PointCloud2>("cloud");
  const ros::Time stamp(1700000000, 250000000);
  pub.publish(RosCloud(Sample(), stamp));

  silhouette_msgs::Detection3DArray got;
  ASSERT_TRUE(detections.WaitFor([&](const auto& m) { return m.header.stamp == stamp; }, &got))
      << ReadFile(dir_ / "node.log");
  EXPECT_EQ(got.header.frame_id, "laser");
  EXPECT_GT(got.call_ms, 0);
  ExpectSameDetections(got, want);

  visualization_msgs::MarkerArray drawn;
  ASSERT_TRUE(markers.WaitFor(
      [&](const auto& m) { return !m.markers.empty() && m.markers[0].header.stamp == stamp; },
      &drawn));
  ASSERT_EQ(drawn.markers.size(), 1 + 2 * got.detections.size());
  EXPECT_EQ(drawn.markers[0].action, visualization_msgs::Marker::DELETEALL);
  for (size_t i = 0; i < got.detections.size(); ++i) {
    const visualization_msgs::Marker& box = drawn.markers[1 + 2 * i];
    const visualization_msgs::Marker& label = drawn.markers[2 + 2 * i];
    EXPECT_EQ(box.header.frame_id, "laser");
    EXPECT_EQ(box.type, visualization_msgs::Marker::CUBE);
    EXPECT_DOUBLE_EQ(box.pose.position.x, got.detections[i].bbox.center.position.x);
    EXPECT_DOUBLE_EQ(box.scale.z, std::max(got.detections[i].bbox.size.z, 0.01));
    EXPECT_EQ(label.type, visualization_msgs::Marker::TEXT_VIEW_FACING);
    EXPECT_EQ(label.text.rfind(got.detections[i].results[0].class_id, 0), 0u) << label.text;
  }
}

// A rectified pair with its two CameraInfo, stamped alike, comes back as the square
// class with a box at the square's depth and size, in the left camera's frame.
TEST_F(RosNodeTest, StereoPairGetsItsClassAndABoxAtItsDepth) {
  const testing::RosStereoPair pair = testing::SquarePair(false);
  Collector<silhouette_msgs::Detection3DArray> detections(std::string(kNs) + "/stereo/detections");
  Collector<visualization_msgs::MarkerArray> markers(std::string(kNs) + "/stereo/markers");
  ros::Publisher left = PublisherTo<sensor_msgs::Image>("left/image_rect_color");
  ros::Publisher right = PublisherTo<sensor_msgs::Image>("right/image_rect_color");
  ros::Publisher left_info = PublisherTo<sensor_msgs::CameraInfo>("left/camera_info");
  ros::Publisher right_info = PublisherTo<sensor_msgs::CameraInfo>("right/camera_info");
  const ros::Time stamp(1700000100, 0);
  left_info.publish(RosInfo(pair, false, stamp));
  right_info.publish(RosInfo(pair, true, stamp));
  left.publish(RosImage(pair.left, stamp));
  right.publish(RosImage(pair.right, stamp));

  silhouette_msgs::Detection3DArray got;
  ASSERT_TRUE(detections.WaitFor([&](const auto& m) { return m.header.stamp == stamp; }, &got))
      << ReadFile(dir_ / "node.log");
  EXPECT_EQ(got.header.frame_id, "left_optical");
  ASSERT_EQ(got.detections.size(), 1u);
  const silhouette_msgs::Detection3D& d = got.detections[0];
  EXPECT_EQ(d.results[0].class_id, "square");
  EXPECT_GT(d.num_points, 1u);
  EXPECT_NEAR(d.bbox.center.position.z, pair.depth_m, 0.1);
  EXPECT_NEAR(d.bbox.center.position.x, 0, 0.05);  // the square is centred on the axis
  EXPECT_NEAR(d.bbox.center.position.y, 0, 0.05);
  EXPECT_NEAR(d.bbox.size.x, pair.side_m, 0.1 * pair.side_m);
  EXPECT_NEAR(d.bbox.size.y, pair.side_m, 0.1 * pair.side_m);
  visualization_msgs::MarkerArray drawn;
  ASSERT_TRUE(markers.WaitFor(
      [&](const auto& m) { return !m.markers.empty() && m.markers[0].header.stamp == stamp; },
      &drawn));
  ASSERT_EQ(drawn.markers.size(), 3u);
  EXPECT_EQ(drawn.markers[1].header.frame_id, "left_optical");
}

// A burst of clouds faster than the service answers: nothing is queued beyond
// queue_size (1); every message published is answered, counted as dropped from the
// queue, or counted as lost before it (a gap in header.seq); the newest is always
// answered; answers come in publishing order.
TEST_F(RosNodeTest, BurstIsAnsweredOrCountedNeverQueued) {
  Collector<silhouette_msgs::Detection3DArray> detections(std::string(kNs) + "/detections");
  Collector<silhouette_msgs::NodeStats> stats(std::string(kNs) + "/silhouette_node/stats");
  ros::Publisher pub = PublisherTo<sensor_msgs::PointCloud2>("cloud");
  // The counters before the burst: one cloud, answered.
  const ros::Time probe(1700000199, 0);
  pub.publish(RosCloud(Sample(), probe));
  ASSERT_TRUE(detections.WaitFor([&](const auto& m) { return m.header.stamp == probe; }, nullptr))
      << ReadFile(dir_ / "node.log");
  silhouette_msgs::NodeStats before;
  ASSERT_TRUE(stats.WaitFor(
      [&](const auto& s) {
        return s.input == "scan" && s.published + s.dropped + s.failed == s.received;
      },
      &before));

  const int burst = 12;
  std::vector<ros::Time> stamps;
  for (int i = 0; i < burst; ++i) {
    stamps.emplace_back(1700000200 + i, 0);
    pub.publish(RosCloud(Sample(), stamps.back()));
  }
  ASSERT_TRUE(
      detections.WaitFor([&](const auto& m) { return m.header.stamp == stamps.back(); }, nullptr))
      << ReadFile(dir_ / "node.log");
  silhouette_msgs::NodeStats after;
  ASSERT_TRUE(stats.WaitFor(
      [&](const auto& s) {
        return s.input == "scan" && s.received + s.lost == before.received + before.lost + burst &&
               s.published + s.dropped + s.failed == s.received;
      },
      &after))
      << "last: " << stats.messages().back();
  std::printf(
      "burst of %d: %llu received (%llu answered, %llu dropped from the queue), %llu lost "
      "before the node\n",
      burst, static_cast<unsigned long long>(after.received - before.received),
      static_cast<unsigned long long>(after.published - before.published),
      static_cast<unsigned long long>(after.dropped - before.dropped),
      static_cast<unsigned long long>(after.lost - before.lost));
  EXPECT_EQ(after.queue_size, 1u);
  EXPECT_EQ(after.failed, 0u);
  // Answers of this burst, in order, each a stamp that was sent, the newest among them.
  std::vector<ros::Time> answered;
  for (const auto& m : detections.messages()) {
    if (m.header.stamp >= stamps.front()) answered.push_back(m.header.stamp);
  }
  ASSERT_FALSE(answered.empty());
  EXPECT_EQ(answered.back(), stamps.back());
  EXPECT_EQ(answered.size(), after.published - before.published);
  for (size_t i = 1; i < answered.size(); ++i) EXPECT_LT(answered[i - 1], answered[i]);
}

// A parameter of the wrong type stops the node at start with its name; a refused call
// (an unknown class among the bracketed names of the command line) is counted as
// failed, publishes no detection array, and the node carries on.
TEST_F(RosNodeTest, BadParametersAndRefusedCallsAreNamedAndCounted) {
  // As a launch file would set it: a list, of numbers.
  XmlRpc::XmlRpcValue numbers;
  numbers[0] = 1;
  numbers[1] = 2;
  ros::param::set("/silhouette_bad_list/silhouette_node/classes", numbers);
  for (const auto& [ns, arg, message] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"/silhouette_bad", "_queue_size:=two", "~queue_size: must be an integer"},
           {"/silhouette_bad", "_queue_size:=0", "~queue_size: must be at least 1"},
           {"/silhouette_bad_list", "_scan:=true", "~classes: must be a list of class names"},
           {"/silhouette_bad", "_min_margin:=high", "~min_margin: must be a number"}}) {
    const pid_t bad = testing::StartNode(dir_, ns, server_->address(), 1, {arg}, "bad_node.log");
    int status = 0;
    for (int i = 0; i < 1200 && ::waitpid(bad, &status, WNOHANG) != bad; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!WIFEXITED(status)) Interrupt(bad);  // still running: it took the parameter
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << arg << ": " << status;
    EXPECT_NE(ReadFile(dir_ / "bad_node.log").find(message), std::string::npos)
        << arg << ":\n"
        << ReadFile(dir_ / "bad_node.log");
  }

  const std::string ns = "/silhouette_refused";
  const pid_t node =
      testing::StartNode(dir_, ns, server_->address(), 1,
                         {"_classes:=[person, nobody]", "_stereo:=false"}, "refused_node.log");
  Collector<silhouette_msgs::NodeStats> stats(ns + "/silhouette_node/stats");
  Collector<silhouette_msgs::Detection3DArray> detections(ns + "/detections");
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>(ns + "/cloud", 10);
  ASSERT_TRUE(testing::WaitForSubscriber(pub)) << ReadFile(dir_ / "refused_node.log");
  pub.publish(RosCloud(Sample(), ros::Time(1700000400, 0)));
  silhouette_msgs::NodeStats after;
  ASSERT_TRUE(stats.WaitFor([](const auto& s) { return s.failed == 1; }, &after))
      << ReadFile(dir_ / "refused_node.log");
  EXPECT_EQ(after.received, 1u);
  EXPECT_EQ(after.published, 0u);
  EXPECT_TRUE(detections.messages().empty());
  Interrupt(node);
  const std::string log = ReadFile(dir_ / "refused_node.log");
  EXPECT_NE(log.find("NOT_FOUND"), std::string::npos) << log;
  EXPECT_NE(log.find("nobody"), std::string::npos) << log;
}

// `rosbag record` of the published clouds, read back by `silhouette recognize FILE.bag
// --topic T`: one JSON line per message, with its stamp and the service's answer.
TEST_F(RosNodeTest, RecordedBagThroughTheCli) {
  const std::string topic = std::string(kNs) + "/recorded_cloud";
  const fs::path bag = dir_ / "clouds.bag";
  testing::SpawnOptions group;
  group.die_with_parent = true;
  group.own_process_group = true;
  const std::string notes = std::string(kNs) + "/notes";  // not clouds
  const pid_t recorder = SpawnChild({"rosbag", "record", "-O", bag.string(), topic, notes},
                                    (dir_ / "record.log").string(), group);
  ASSERT_GT(recorder, 0);
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>(topic, 10);
  ros::Publisher note_pub = nh.advertise<std_msgs::String>(notes, 10);
  ASSERT_TRUE(testing::WaitForSubscriber(pub)) << ReadFile(dir_ / "record.log");
  ASSERT_TRUE(testing::WaitForSubscriber(note_pub)) << ReadFile(dir_ / "record.log");
  std_msgs::String note;
  note.data = "recorded beside the clouds";
  note_pub.publish(note);
  const int messages = 3;
  for (int i = 0; i < messages; ++i) {
    pub.publish(RosCloud(Sample(), ros::Time(1700000300 + i, 5000)));
    // One at a time, so the recorder's queue keeps every one.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const int status = Interrupt(recorder, /*group=*/true);
  // The recorder renames clouds.bag.active once it has closed the bag.
  for (int i = 0; i < 300 && !fs::exists(bag); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(fs::exists(bag)) << "status " << status << "\n" << ReadFile(dir_ / "record.log");

  const v1::RecognizeScanResponse want = DirectAnswer(Sample());
  const testing::BinaryRun run =
      testing::RunBuiltBinary("silhouette", "--server " + server_->address() + " recognize " +
                                                bag.string() + " --topic " + topic);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream lines(run.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["message"].get<int>(), n);
    EXPECT_NEAR(j["stamp"].get<double>(), 1700000300 + n + 5e-6, 1e-6);
    EXPECT_EQ(j["frame_id"].get<std::string>(), "laser");
    const nlohmann::json& detections = j["response"]["detections"];
    ASSERT_EQ(detections.size(), static_cast<size_t>(want.detections_size())) << line;
    for (int k = 0; k < want.detections_size(); ++k) {
      EXPECT_EQ(detections[k]["class_name"].get<std::string>(), want.detections(k).class_name());
      EXPECT_DOUBLE_EQ(detections[k]["score"].get<double>(), want.detections(k).score());
    }
    ++n;
  }
  EXPECT_EQ(n, messages) << run.out;

  // A topic the bag does not have: a local error naming the ones it has.
  const testing::BinaryRun wrong = testing::RunBuiltBinary(
      "silhouette",
      "--server " + server_->address() + " recognize " + bag.string() + " --topic /nothing",
      /*merge_stderr=*/true);
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.out.find("no message on topic '/nothing'"), std::string::npos) << wrong.out;
  EXPECT_NE(wrong.out.find(topic + " (sensor_msgs/PointCloud2)"), std::string::npos) << wrong.out;
  // A topic of another type: named, with its type.
  const testing::BinaryRun strings = testing::RunBuiltBinary(
      "silhouette",
      "--server " + server_->address() + " recognize " + bag.string() + " --topic " + notes,
      /*merge_stderr=*/true);
  EXPECT_EQ(strings.exit_code, 1);
  EXPECT_NE(strings.out.find("carries std_msgs/String, not sensor_msgs/PointCloud2"),
            std::string::npos)
      << strings.out;
  // A file that is not a bag.
  const fs::path fake = dir_ / "fake.bag";
  std::ofstream(fake) << "not a bag";
  const testing::BinaryRun bad = testing::RunBuiltBinary(
      "silhouette",
      "--server " + server_->address() + " recognize " + fake.string() + " --topic " + topic,
      /*merge_stderr=*/true);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find(fake.string() + ": "), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace silhouette
