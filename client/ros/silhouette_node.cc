#include "client/ros/silhouette_node.h"

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <silhouette_msgs/NodeStats.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <sstream>

#include "client/ros/detection_messages.h"
#include "client/ros/drop_oldest_queue.h"
#include "client/ros/ros_wire.h"
#include "client/ros/sequence_gaps.h"

namespace silhouette {
namespace {

// A synchronised stereo message set.
struct StereoInput {
  sensor_msgs::Image::ConstPtr left, right;
  sensor_msgs::CameraInfo::ConstPtr left_info, right_info;
};

// One input's queue, worker thread and counters. `handle` makes the call and publishes;
// false when the call failed.
template <typename Item>
class InputWorker {
 public:
  InputWorker(std::string input, size_t queue_size, ros::Publisher stats,
              std::function<bool(const Item&)> handle)
      : queue_(queue_size), stats_pub_(std::move(stats)), handle_(std::move(handle)) {
    stats_.input = std::move(input);
    stats_.queue_size = static_cast<uint32_t>(queue_.capacity());
    thread_ = std::thread([this] { Run(); });
  }
  ~InputWorker() {
    queue_.Close();
    thread_.join();
  }

  // From the subscription's callback (one thread): never blocks on a call.
  void CountArrival(const std::string& publisher, uint32_t seq) {
    const uint64_t lost = gaps_.Lost(publisher, seq);
    if (lost == 0) return;
    std::lock_guard<std::mutex> lock(mu_);
    stats_.lost += lost;
    ROS_WARN_THROTTLE(5, "silhouette_node: %s: %llu message(s) lost before reaching the node",
                      stats_.input.c_str(), static_cast<unsigned long long>(stats_.lost));
  }

  // From the subscription's callback: never blocks on a call.
  void Push(Item item) {
    {
      // Counted before the worker can take it, so published + dropped + failed never
      // passes received.
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.received;
    }
    const bool dropped = queue_.Push(std::move(item));
    if (dropped) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.dropped;
      ROS_WARN_THROTTLE(5, "silhouette_node: %s: %llu message(s) dropped so far (queue_size %u)",
                        stats_.input.c_str(), static_cast<unsigned long long>(stats_.dropped),
                        stats_.queue_size);
      PublishStatsLocked();
    }
  }

 private:
  void Run() {
    while (std::optional<Item> item = queue_.Pop()) {
      const bool ok = handle_(*item);
      std::lock_guard<std::mutex> lock(mu_);
      ++(ok ? stats_.published : stats_.failed);
      PublishStatsLocked();
    }
  }

  void PublishStatsLocked() {
    stats_.header.stamp = ros::Time::now();
    stats_pub_.publish(stats_);
  }

  DropOldestQueue<Item> queue_;
  ros::Publisher stats_pub_;
  std::function<bool(const Item&)> handle_;
  SequenceGaps gaps_;
  std::mutex mu_;
  silhouette_msgs::NodeStats stats_;
  std::thread thread_;
};

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

struct SilhouetteNode::Pipelines {
  using ExactPolicy =
      message_filters::sync_policies::ExactTime<sensor_msgs::Image, sensor_msgs::Image,
                                                sensor_msgs::CameraInfo, sensor_msgs::CameraInfo>;
  using ApproximatePolicy = message_filters::sync_policies::ApproximateTime<
      sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo, sensor_msgs::CameraInfo>;

  NodeParams params;
  std::unique_ptr<v1::Recognition::Stub> stub;
  ros::Publisher detections, markers, stereo_detections, stereo_markers, stats;
  // Workers before the subscriptions that feed them, so they are destroyed after.
  std::unique_ptr<InputWorker<sensor_msgs::PointCloud2::ConstPtr>> scan_worker;
  std::unique_ptr<InputWorker<StereoInput>> stereo_worker;
  ros::Subscriber cloud_sub;
  message_filters::Subscriber<sensor_msgs::Image> left_sub, right_sub;
  message_filters::Subscriber<sensor_msgs::CameraInfo> left_info_sub, right_info_sub;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_sync;
  std::unique_ptr<message_filters::Synchronizer<ApproximatePolicy>> approximate_sync;

  bool RecognizeCloud(const sensor_msgs::PointCloud2::ConstPtr& cloud) {
    v1::RecognizeScanRequest req;
    PointCloudFromRos(*cloud, req.mutable_scan());
    for (const std::string& c : params.classes) req.mutable_options()->add_classes(c);
    req.mutable_options()->set_min_margin(params.min_margin);
    v1::RecognizeScanResponse resp;
    grpc::ClientContext ctx;
    PrepareCall(ctx, params.connection);
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status s = stub->RecognizeScan(&ctx, req, &resp);
    if (!s.ok()) {
      ROS_WARN_THROTTLE(5, "silhouette_node: RecognizeScan: %s: %s",
                        StatusCodeName(static_cast<StatusCode>(s.error_code())),
                        s.error_message().c_str());
      return false;
    }
    silhouette_msgs::Detection3DArray out = ScanDetectionsToRos(resp, cloud->header);
    out.call_ms = MsSince(start);
    markers.publish(DetectionMarkers(out, "silhouette/scan"));
    detections.publish(out);
    return true;
  }

  bool RecognizePair(const StereoInput& in) {
    v1::RecognizeStereoRequest req;
    StereoPairFromRos(*in.left, *in.right, *in.left_info, *in.right_info, req.mutable_pair());
    for (const std::string& c : params.stereo_classes) req.add_classes(c);
    v1::RecognizeStereoResponse resp;
    grpc::ClientContext ctx;
    PrepareCall(ctx, params.connection);
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status s = stub->RecognizeStereo(&ctx, req, &resp);
    if (!s.ok()) {
      ROS_WARN_THROTTLE(5, "silhouette_node: RecognizeStereo: %s: %s",
                        StatusCodeName(static_cast<StatusCode>(s.error_code())),
                        s.error_message().c_str());
      return false;
    }
    silhouette_msgs::Detection3DArray out =
        StereoDetectionsToRos(resp, in.left->header, *in.left_info);
    out.call_ms = MsSince(start);
    stereo_markers.publish(DetectionMarkers(out, "silhouette/stereo"));
    stereo_detections.publish(out);
    return true;
  }

  void OnPair(const sensor_msgs::Image::ConstPtr& left, const sensor_msgs::Image::ConstPtr& right,
              const sensor_msgs::CameraInfo::ConstPtr& left_info,
              const sensor_msgs::CameraInfo::ConstPtr& right_info) {
    stereo_worker->Push(StereoInput{left, right, left_info, right_info});
  }
};

namespace {

// A private parameter read strictly: absent keeps `*value`; present but of another type
// is an error naming it (roscpp's param() would quietly keep the default, and a
// `_queue_size:=two` would go unnoticed). Integers are taken where a double is asked.
template <typename T>
Status ReadParam(const ros::NodeHandle& pnh, const std::string& name, const char* type, T* value) {
  if (!pnh.hasParam(name) || pnh.getParam(name, *value)) return Status::Ok();
  return Status::InvalidArgument("~" + name + ": must be " + type);
}

// A string parameter; a number given on the command line (`_token:=1234`, which
// rosparam reads as an integer) is taken as its text.
Status ReadStringParam(const ros::NodeHandle& pnh, const std::string& name, std::string* value) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return Status::Ok();
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    *value = static_cast<std::string>(v);
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *value = std::to_string(static_cast<int>(v));
  } else {
    return Status::InvalidArgument("~" + name + ": must be a string");
  }
  return Status::Ok();
}

// Class names: a list (a launch file's or rosparam's YAML), or one string of names
// separated by commas, optionally in brackets (`_classes:=person,cup` or
// `_classes:="[person, cup]"`: roscpp reads a command-line value as a plain string).
Status ReadNamesParam(const ros::NodeHandle& pnh, const std::string& name,
                      std::vector<std::string>* names) {
  if (!pnh.hasParam(name) || pnh.getParam(name, *names)) return Status::Ok();
  std::string text;
  if (!pnh.getParam(name, text)) {
    return Status::InvalidArgument("~" + name +
                                   ": must be a list of class names or a comma-separated string");
  }
  if (text.size() >= 2 && text.front() == '[' && text.back() == ']') {
    text = text.substr(1, text.size() - 2);
  }
  names->clear();
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const size_t first = item.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    names->push_back(item.substr(first, item.find_last_not_of(" \t") - first + 1));
  }
  return Status::Ok();
}

}  // namespace

Result<NodeParams> ReadNodeParams(const ros::NodeHandle& pnh) {
  NodeParams p;
  GlobalFlags& g = p.connection;
  g.timeout_s = 10;  // a robot waits less for an answer than a person at a terminal
  SILHOUETTE_RETURN_IF_ERROR(ReadStringParam(pnh, "server", &g.server));
  SILHOUETTE_RETURN_IF_ERROR(ReadStringParam(pnh, "token", &g.token));
  if (g.token.empty()) {
    if (const char* env = std::getenv("SILHOUETTE_TOKEN")) g.token = env;
  }
  SILHOUETTE_RETURN_IF_ERROR(ReadStringParam(pnh, "tls_ca", &g.tls_ca));
  SILHOUETTE_RETURN_IF_ERROR(ReadStringParam(pnh, "tls_cert", &g.tls_cert));
  SILHOUETTE_RETURN_IF_ERROR(ReadStringParam(pnh, "tls_key", &g.tls_key));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "timeout_s", "a number", &g.timeout_s));
  SILHOUETTE_RETURN_IF_ERROR(ReadNamesParam(pnh, "classes", &p.classes));
  SILHOUETTE_RETURN_IF_ERROR(ReadNamesParam(pnh, "stereo_classes", &p.stereo_classes));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "min_margin", "a number", &p.min_margin));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "queue_size", "an integer", &p.queue_size));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "scan", "true or false", &p.scan));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "stereo", "true or false", &p.stereo));
  SILHOUETTE_RETURN_IF_ERROR(
      ReadParam(pnh, "approximate_sync", "true or false", &p.approximate_sync));
  SILHOUETTE_RETURN_IF_ERROR(ReadParam(pnh, "sync_slop_s", "a number", &p.sync_slop_s));
  if (p.queue_size < 1) return Status::InvalidArgument("~queue_size: must be at least 1");
  if (!(g.timeout_s > 0)) return Status::InvalidArgument("~timeout_s: must be positive");
  if (!(p.sync_slop_s >= 0)) return Status::InvalidArgument("~sync_slop_s: must be >= 0");
  if (!p.scan && !p.stereo) {
    return Status::InvalidArgument("~scan and ~stereo: both false, nothing to subscribe to");
  }
  return p;
}

SilhouetteNode::SilhouetteNode(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params,
                               std::shared_ptr<grpc::Channel> channel)
    : pipelines_(std::make_unique<Pipelines>()) {
  Pipelines& p = *pipelines_;
  p.params = std::move(params);
  p.stub = v1::Recognition::NewStub(channel);
  p.stats = pnh.advertise<silhouette_msgs::NodeStats>("stats", 10);
  const auto queue = static_cast<size_t>(p.params.queue_size);
  if (p.params.scan) {
    p.detections = nh.advertise<silhouette_msgs::Detection3DArray>("detections", 10);
    p.markers = nh.advertise<visualization_msgs::MarkerArray>("markers", 10);
    p.scan_worker = std::make_unique<InputWorker<sensor_msgs::PointCloud2::ConstPtr>>(
        "scan", queue, p.stats,
        [&p](const sensor_msgs::PointCloud2::ConstPtr& c) { return p.RecognizeCloud(c); });
    // roscpp's own queue only hands messages to the callback, which returns at once; a
    // few places absorb a burst that arrives faster than the callback thread runs.
    using CloudEvent = ros::MessageEvent<const sensor_msgs::PointCloud2>;
    ros::SubscribeOptions cloud;
    cloud.initByFullCallbackType<const CloudEvent&>(
        "cloud", static_cast<uint32_t>(queue) + 4, [&p](const CloudEvent& event) {
          const sensor_msgs::PointCloud2::ConstPtr& c = event.getConstMessage();
          p.scan_worker->CountArrival(event.getPublisherName(), c->header.seq);
          p.scan_worker->Push(c);
        });
    cloud.transport_hints = ros::TransportHints().tcpNoDelay();
    p.cloud_sub = nh.subscribe(cloud);
  }
  if (p.params.stereo) {
    p.stereo_detections = nh.advertise<silhouette_msgs::Detection3DArray>("stereo/detections", 10);
    p.stereo_markers = nh.advertise<visualization_msgs::MarkerArray>("stereo/markers", 10);
    p.stereo_worker = std::make_unique<InputWorker<StereoInput>>(
        "stereo", queue, p.stats, [&p](const StereoInput& in) { return p.RecognizePair(in); });
    // A few messages per topic for the synchroniser to pair up; it keeps no more.
    const uint32_t sync_queue = 5;
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    p.left_sub.subscribe(nh, "left/image_rect_color", sync_queue, hints);
    p.right_sub.subscribe(nh, "right/image_rect_color", sync_queue, hints);
    p.left_info_sub.subscribe(nh, "left/camera_info", sync_queue, hints);
    p.right_info_sub.subscribe(nh, "right/camera_info", sync_queue, hints);
    p.left_sub.registerCallback(
        boost::function<void(const ros::MessageEvent<const sensor_msgs::Image>&)>(
            [&p](const ros::MessageEvent<const sensor_msgs::Image>& event) {
              p.stereo_worker->CountArrival(event.getPublisherName(),
                                            event.getConstMessage()->header.seq);
            }));
    if (p.params.approximate_sync) {
      p.approximate_sync =
          std::make_unique<message_filters::Synchronizer<Pipelines::ApproximatePolicy>>(
              Pipelines::ApproximatePolicy(sync_queue), p.left_sub, p.right_sub, p.left_info_sub,
              p.right_info_sub);
      p.approximate_sync->setMaxIntervalDuration(ros::Duration(p.params.sync_slop_s));
      p.approximate_sync->registerCallback(&Pipelines::OnPair, &p);
    } else {
      p.exact_sync = std::make_unique<message_filters::Synchronizer<Pipelines::ExactPolicy>>(
          Pipelines::ExactPolicy(sync_queue), p.left_sub, p.right_sub, p.left_info_sub,
          p.right_info_sub);
      p.exact_sync->registerCallback(&Pipelines::OnPair, &p);
    }
  }
}

SilhouetteNode::~SilhouetteNode() {
  // Stop the inputs first, then the workers (joined by their destructors).
  Pipelines& p = *pipelines_;
  p.cloud_sub.shutdown();
  p.left_sub.unsubscribe();
  p.right_sub.unsubscribe();
  p.left_info_sub.unsubscribe();
  p.right_info_sub.unsubscribe();
  p.exact_sync.reset();
  p.approximate_sync.reset();
  p.scan_worker.reset();
  p.stereo_worker.reset();
}

}  // namespace silhouette
