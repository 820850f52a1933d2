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

#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>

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
    const bool dropped = queue_.Push(std::move(item));
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.received;
    if (dropped) {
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

Result<NodeParams> ReadNodeParams(const ros::NodeHandle& pnh) {
  NodeParams p;
  GlobalFlags& g = p.connection;
  pnh.param<std::string>("server", g.server, g.server);
  pnh.param<std::string>("token", g.token, "");
  if (g.token.empty()) {
    if (const char* env = std::getenv("SILHOUETTE_TOKEN")) g.token = env;
  }
  pnh.param<std::string>("tls_ca", g.tls_ca, "");
  pnh.param<std::string>("tls_cert", g.tls_cert, "");
  pnh.param<std::string>("tls_key", g.tls_key, "");
  pnh.param("timeout_s", g.timeout_s, 10.0);
  pnh.param("classes", p.classes, p.classes);
  pnh.param("stereo_classes", p.stereo_classes, p.stereo_classes);
  pnh.param("min_margin", p.min_margin, p.min_margin);
  pnh.param("queue_size", p.queue_size, p.queue_size);
  pnh.param("scan", p.scan, p.scan);
  pnh.param("stereo", p.stereo, p.stereo);
  pnh.param("approximate_sync", p.approximate_sync, p.approximate_sync);
  pnh.param("sync_slop_s", p.sync_slop_s, p.sync_slop_s);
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
