// The point clouds on one topic of a ROS 1 bag, as the service's wire type, for
// `silhouette recognize FILE.bag --topic T`. Packed by the same code silhouette_node
// uses (client/ros/ros_wire.h), so a cloud reaches the server as the same bytes whether
// it came live or from a bag. Plain types only: the CLI needs no ROS header.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "silhouette/core/result.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// One sensor_msgs/PointCloud2 message of the bag.
struct BagCloud {
  int64_t index = 0;     // 0, 1, ... in the bag's time order
  double stamp_s = 0;    // header.stamp
  uint32_t seq = 0;      // header.seq
  v1::PointCloud cloud;  // frame_id from the header
};

// Calls `on_cloud` for each cloud on `topic` in time order, until it returns false.
// InvalidArgument when the bag cannot be read ("FILE: ..."), when no message is on the
// topic (naming the bag's topics), or when the topic's messages are not
// sensor_msgs/PointCloud2 (naming their type); Unimplemented when this build has no ROS.
Status ForEachBagCloud(const std::string& bag_path, const std::string& topic,
                       const std::function<bool(const BagCloud&)>& on_cloud);

}  // namespace silhouette
