// silhouette_node: see silhouette_node.h. rosrun-style: parameters in the node's private
// namespace (_server:=host:port, _classes:="[person]", ...), topics remapped as usual.
#include <malloc.h>
#include <ros/ros.h>

#include "client/ros/silhouette_node.h"

int main(int argc, char** argv) {
  // Every cloud brings fresh few-MB buffers (roscpp's, the message's, the request's and
  // gRPC's). glibc serves blocks that large with mmap, or trims them off the heap once
  // freed, so each message touched new pages: at ~10 us a page fault on a VM, runs of
  // the latency benchmark came out +8 to +18 ms over RecognizeScan instead of +2
  // (docs/BENCHMARKS.md). Kept on the heap, they are reused. The same setting as the
  // Python client's (client/python/silhouette_client/_allocator.py).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  ros::init(argc, argv, "silhouette_node");
  ros::NodeHandle node, private_node("~");
  silhouette::Result<silhouette::NodeParams> params = silhouette::ReadNodeParams(private_node);
  if (!params.ok()) {
    ROS_FATAL("silhouette_node: %s", params.status().ToString().c_str());
    return 1;
  }
  silhouette::Result<std::shared_ptr<grpc::Channel>> channel =
      silhouette::Connect(params->connection);
  if (!channel.ok()) {
    ROS_FATAL("silhouette_node: %s", channel.status().ToString().c_str());
    return 1;
  }
  ROS_INFO("silhouette_node: serving %s%s%s to %s", params->scan ? "clouds" : "",
           params->scan && params->stereo ? " and " : "", params->stereo ? "stereo pairs" : "",
           params->connection.server.c_str());
  {
    // One callback thread: the callbacks only queue; the workers make the calls.
    silhouette::SilhouetteNode running(node, private_node, *std::move(params), *channel);
    ros::spin();
  }
  return 0;
}
