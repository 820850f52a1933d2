// silhouette_node: a ROS 1 node between a robot's sensors and the service. It subscribes
// to an organized sensor_msgs/PointCloud2 and to a rectified stereo pair with its two
// CameraInfo (time-synchronised), calls RecognizeScan / RecognizeStereo, and publishes
// silhouette_msgs/Detection3DArray and a visualization_msgs/MarkerArray per input
// message, with the input's header.
//
// Topics (relative: remap them): in `cloud`, `left/image_rect_color`,
// `right/image_rect_color`, `left/camera_info`, `right/camera_info`; out `detections`,
// `markers`, `stereo/detections`, `stereo/markers`, and `~stats` (silhouette_msgs/
// NodeStats). Each input has one worker thread and a DropOldestQueue of `queue_size`:
// a message that arrives while the queue is full pushes out the oldest, and is counted.
#pragma once

#include <ros/ros.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/client_common.h"
#include "silhouette/core/result.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {

struct NodeParams {
  // ~server, ~token (else $SILHOUETTE_TOKEN), ~tls_ca, ~tls_cert, ~tls_key, ~timeout_s
  // (10 s here): as the CLI's flags of those names.
  GlobalFlags connection;
  // ~classes: the range classes to try (a list, or one comma-separated string); empty:
  // every trained class.
  std::vector<std::string> classes;
  // ~stereo_classes: the stereo classes to try; empty: every class with stereo examples.
  std::vector<std::string> stereo_classes;
  // ~min_margin: a range detection is published when score - threshold >= it (the
  // server's default 0, the paper's margin).
  double min_margin = 0;
  // ~queue_size: messages waiting per input. 1: the newest only, so what the robot gets
  // back is about its latest scan, at the cost of dropping the rest while a call runs.
  int queue_size = 1;
  // ~scan, ~stereo: which inputs to subscribe to.
  bool scan = true;
  bool stereo = true;
  // ~approximate_sync: pair images and infos by nearest stamps (within ~sync_slop_s)
  // instead of equal ones. stereo_image_proc stamps a rectified pair alike, so exact is
  // the default.
  bool approximate_sync = false;
  double sync_slop_s = 0.01;
};

// Reads the private parameters above; InvalidArgument naming the parameter when one is
// of the wrong type or out of range ("~queue_size: must be an integer", "~queue_size:
// must be at least 1").
Result<NodeParams> ReadNodeParams(const ros::NodeHandle& private_node);

class SilhouetteNode {
 public:
  // Subscribes at once; calls go over `channel`.
  SilhouetteNode(ros::NodeHandle node, ros::NodeHandle private_node, NodeParams params,
                 std::shared_ptr<grpc::Channel> channel);
  // Closes the queues and joins the workers (a call in flight finishes first).
  ~SilhouetteNode();
  SilhouetteNode(const SilhouetteNode&) = delete;
  SilhouetteNode& operator=(const SilhouetteNode&) = delete;

 private:
  struct Pipelines;
  std::unique_ptr<Pipelines> pipelines_;
};

}  // namespace silhouette
