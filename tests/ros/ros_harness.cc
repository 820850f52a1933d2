#include "tests/ros/ros_harness.h"

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/testing/child_process.h"

namespace silhouette::testing {

namespace fs = std::filesystem;

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  ::close(fd);
  return port;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int Interrupt(pid_t pid, bool group, double grace_s) {
  if (pid <= 0) return -1;
  ::kill(group ? -pid : pid, SIGINT);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(int(grace_s * 1000));
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(group ? -pid : pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

sensor_msgs::PointCloud2 RosCloud(const v1::PointCloud& wire, const ros::Time& stamp,
                                  const std::string& frame_id) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = stamp;
  c.header.frame_id = frame_id;
  c.height = wire.height();
  c.width = wire.width();
  for (const v1::PointField& f : wire.fields()) {
    sensor_msgs::PointField r;
    r.name = f.name();
    r.offset = f.offset();
    r.datatype = static_cast<uint8_t>(f.datatype());
    r.count = f.count();
    c.fields.push_back(r);
  }
  c.is_bigendian = false;
  c.point_step = wire.point_step();
  c.row_step = wire.row_step();
  c.data.assign(wire.data().begin(), wire.data().end());
  c.is_dense = wire.is_dense();
  return c;
}

bool WaitForSubscriber(const ros::Publisher& publisher, double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(int(timeout_s * 1000));
  while (publisher.getNumSubscribers() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return publisher.getNumSubscribers() > 0;
}

pid_t StartRosMaster(const fs::path& dir, const std::string& node_name, std::string* error) {
  const int port = FreePort();
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", master.c_str(), 1);
  ::setenv("ROS_HOME", dir.c_str(), 1);
  ::setenv("ROS_LOG_DIR", (dir / "log").c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  SpawnOptions die;
  die.die_with_parent = true;
  const pid_t pid =
      SpawnChild({"roscore", "-p", std::to_string(port)}, (dir / "roscore.log").string(), die);
  if (pid <= 0) {
    *error = "cannot start roscore";
    return -1;
  }
  int argc = 1;
  std::string name = node_name;
  char* argv[] = {name.data(), nullptr};
  ros::init(argc, argv, node_name, ros::init_options::NoSigintHandler);
  // roscore is Python: a few seconds, more on a busy machine.
  for (int i = 0; i < 600 && !ros::master::check(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!ros::master::check()) {
    *error = "roscore did not answer on " + master + ":\n" + ReadFile(dir / "roscore.log");
    Interrupt(pid);
    return -1;
  }
  return pid;
}

pid_t StartNode(const fs::path& dir, const std::string& ns, const std::string& server,
                int queue_size, const std::vector<std::string>& extra_args,
                const std::string& log_name) {
  SpawnOptions die;
  die.die_with_parent = true;
  std::vector<std::string> args = {std::string(SILHOUETTE_BIN_DIR) + "/silhouette_node",
                                   "__ns:=" + ns, "_server:=" + server,
                                   "_queue_size:=" + std::to_string(queue_size)};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  return SpawnChild(args, (dir / log_name).string(), die);
}

}  // namespace silhouette::testing
