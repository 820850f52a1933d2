// ForEachBagCloud in a build without ROS (SILHOUETTE_WITH_ROS off or its packages
// missing): the CLI still runs and says what it lacks.
#include "client/bag_clouds.h"

namespace silhouette {

Status ForEachBagCloud(const std::string& bag_path, const std::string& /*topic*/,
                       const std::function<bool(const BagCloud&)>& /*on_cloud*/) {
  return Status::Unimplemented(bag_path +
                               ": this silhouette was built without ROS (librosbag-storage-dev); "
                               "rebuild with -DSILHOUETTE_WITH_ROS=ON to read bags");
}

}  // namespace silhouette
