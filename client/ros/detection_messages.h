// The service's answers as the node publishes them: silhouette_msgs/Detection3DArray
// (vision_msgs' shape) in the input's frame, and a visualization_msgs/MarkerArray of the
// same boxes for RViz.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <silhouette_msgs/Detection3DArray.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// One Detection3D per detection, best first: the class, score, margin and model
// version; the box centred on the centroid of the detection's points with their
// axis-aligned extent. The points are in the cloud's frame (the node sends no sensor
// pose), so the boxes are too. `header` is the cloud's.
silhouette_msgs::Detection3DArray ScanDetectionsToRos(const v1::RecognizeScanResponse& response,
                                                      const std_msgs::Header& header);

// The pair's answer, when there is one (else no detection): the accepted class with its
// rule's score, and a box in the left camera's optical frame: its x-y face is the left
// image's box back-projected at the median depth of the triangulated curve matches
// (Byeon 2010 sec. 3.3), its depth their spread in z. Without matches, no box (size 0).
// `header` is the left image's; `left_info` gives the intrinsics.
silhouette_msgs::Detection3DArray StereoDetectionsToRos(const v1::RecognizeStereoResponse& response,
                                                        const std_msgs::Header& header,
                                                        const sensor_msgs::CameraInfo& left_info);

// A translucent cube and a text label (class, margin or score) per detection, in the
// detections' frame, namespace `ns`; first a DELETEALL, so boxes of the previous
// message do not linger.
visualization_msgs::MarkerArray DetectionMarkers(
    const silhouette_msgs::Detection3DArray& detections, const std::string& ns);

}  // namespace silhouette
