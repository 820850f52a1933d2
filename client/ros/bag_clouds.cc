// ForEachBagCloud on Debian's rosbag_storage.
#include "client/bag_clouds.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <set>

#include "client/ros/ros_wire.h"

namespace silhouette {

Status ForEachBagCloud(const std::string& bag_path, const std::string& topic,
                       const std::function<bool(const BagCloud&)>& on_cloud) {
  try {
    rosbag::Bag bag;
    bag.open(bag_path, rosbag::bagmode::Read);
    rosbag::View on_topic(bag, rosbag::TopicQuery(topic));
    if (on_topic.size() == 0) {
      std::set<std::string> topics;
      for (const rosbag::ConnectionInfo* c : rosbag::View(bag).getConnections()) {
        topics.insert(c->topic + " (" + c->datatype + ")");
      }
      std::string list;
      for (const std::string& t : topics) list += (list.empty() ? "" : ", ") + t;
      return Status::InvalidArgument(bag_path + ": no message on topic '" + topic +
                                     "'; the bag has " + (list.empty() ? "no messages" : list));
    }
    BagCloud item;
    for (const rosbag::MessageInstance& m : on_topic) {
      sensor_msgs::PointCloud2::ConstPtr cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (cloud == nullptr) {
        return Status::InvalidArgument(bag_path + ": topic '" + topic + "' carries " +
                                       m.getDataType() + ", not sensor_msgs/PointCloud2");
      }
      item.stamp_s = cloud->header.stamp.toSec();
      item.seq = cloud->header.seq;
      PointCloudFromRos(*cloud, &item.cloud);
      if (!on_cloud(item)) break;
      ++item.index;
    }
  } catch (const rosbag::BagException& e) {
    // Not a bag, truncated, an unknown compression, or unreadable.
    return Status::InvalidArgument(bag_path + ": " + e.what());
  } catch (const ros::Exception& e) {
    // A message that does not deserialize (a damaged chunk).
    return Status::InvalidArgument(bag_path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace silhouette
