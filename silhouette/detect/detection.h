// The answer of the range pipeline for one scan.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/detect/segmenter.h"

namespace silhouette {

struct Detection {
  std::string class_name;
  int64_t class_id = 0;
  int64_t model_version = 0;
  // Combined decision value of the class's descriptor SVMs; a detection is reported
  // when score >= threshold + requested margin.
  double score = 0;
  double threshold = 0;
  int view_index = 0;     // which requested view the contour was found in
  int contour_index = 0;  // index into that view's contours: the largest part
  std::vector<int> parts;  // the view's contours it unites (ascending); one: a single contour
  Contour contour;         // outline in that view's range image (of the union of the parts)
  // Of the scan points of the parts (pixel -> point map), scanner frame, metres.
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent_m = Eigen::Vector3d::Zero();  // axis-aligned size
  int num_points = 0;
};

struct Recognition {
  std::vector<Detection> detections;  // by decreasing score - threshold
  std::vector<ViewSegmentation> views;
  int contours_considered = 0;    // the views' contours
  int candidates_considered = 0;  // contours and unions classified
  StageTimes times;
};

}  // namespace silhouette
