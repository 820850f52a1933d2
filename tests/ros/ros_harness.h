// What the ROS test and the ROS latency benchmark share: a throw-away roscore on a free
// loopback port (everything ROS writes kept in one folder), silhouette_node started
// against a server, a collector of one topic's messages, and clouds as a driver
// publishes them. C++17, with the ROS 1 headers.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "silhouette/v1/silhouette.pb.h"

namespace silhouette::testing {

// A loopback port nobody listens on now (the kernel's choice for port 0).
int FreePort();

std::string ReadFile(const std::filesystem::path& path);

// SIGINT (what rosbag record, roscore and the node shut down cleanly on) to the process,
// or to its process group when it leads one (`rosbag record` runs the recorder as its
// child), then SIGKILL after `grace_s`; waits. Returns the exit status, or -1.
int Interrupt(pid_t pid, bool group = false, double grace_s = 20);

// Starts roscore on a free port with ROS_MASTER_URI, ROS_HOME and ROS_LOG_DIR pointing
// there and into `dir`, then ros::init()s this process as `node_name` (no SIGINT
// handler) and waits until the master answers. Returns roscore's pid, or -1 with
// `error` set (its log). The caller calls ros::shutdown() and Interrupt()s it.
pid_t StartRosMaster(const std::filesystem::path& dir, const std::string& node_name,
                     std::string* error);

// Starts <bin>/silhouette_node in namespace `ns`, against `server`, with `queue_size`
// and `extra_args` (more _param:=value); its log in dir/<log_name>. Dies with this
// process.
pid_t StartNode(const std::filesystem::path& dir, const std::string& ns, const std::string& server,
                int queue_size, const std::vector<std::string>& extra_args = {},
                const std::string& log_name = "node.log");

// Whether `publisher` has a subscriber within `timeout_s` (roscpp connects
// subscribers in the background after advertise()).
bool WaitForSubscriber(const ros::Publisher& publisher, double timeout_s = 120);

// The wire cloud as a driver publishes it, in frame `frame_id`.
sensor_msgs::PointCloud2 RosCloud(const v1::PointCloud& wire, const ros::Time& stamp,
                                  const std::string& frame_id = "laser");

// Keeps every message of one topic; waits for one that satisfies a predicate.
template <typename M>
class Collector {
 public:
  explicit Collector(const std::string& topic) {
    ros::NodeHandle nh;
    sub_ = nh.subscribe<M>(
        topic, 1000,
        [this](const typename M::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mu_);
          messages_.push_back(*m);
          changed_.notify_all();
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }

  // The first message for which `want` holds, waiting up to `timeout_s`; false if none.
  bool WaitFor(const std::function<bool(const M&)>& want, M* out, double timeout_s = 120) {
    std::unique_lock<std::mutex> lock(mu_);
    return changed_.wait_for(lock, std::chrono::milliseconds(int(timeout_s * 1000)), [&] {
      for (const M& m : messages_) {
        if (want(m)) {
          if (out != nullptr) *out = m;
          return true;
        }
      }
      return false;
    });
  }

  std::vector<M> messages() {
    std::lock_guard<std::mutex> lock(mu_);
    return messages_;
  }

 private:
  ros::Subscriber sub_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::vector<M> messages_;
};

}  // namespace silhouette::testing
