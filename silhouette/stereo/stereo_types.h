// The plain data of the stereo pipeline for non-textured objects (Byeon 2010, the
// thesis of ../shared/REFERENCE.md section D), passed between its stages:
//   stereo pair -> colour (ColourClusterer / ColourSegmenter) -> object mask and
//   boundary -> curve features (CurveFeatureDetector) -> left/right matches
//   (StereoMatcher) -> 3D points and the object's 3D scale (ObjectScale) -> match
//   against stored signatures (StereoRecogniser).
// Images are OpenCV matrices: colour CV_8UC3 in OpenCV's BGR order (as cv::imdecode
// gives them), masks CV_8UC1 with 0 / 255.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace silhouette {

// A colour as three doubles in [0, 255], in the order R, G, B (not OpenCV's BGR: the
// palette and the descriptors are documented and stored in RGB).
using Rgb = Eigen::Vector3d;

// The thesis's colour descriptor of an object (sec. 3.1): the mean colour of each of its
// one or two largest regions after clustering to the model palette, largest first.
struct ColourDescriptor {
  struct Region {
    Rgb mean;                  // mean colour of the region's pixels (original colours)
    int palette_index = -1;    // the model colour its pixels were assigned to
    double area_fraction = 0;  // of the object's kept pixels
  };
  std::vector<Region> regions;  // 1 or 2
};

// One curve feature on an object's boundary (sec. 3.2).
struct CurveFeature {
  cv::Point2d point;       // image position (the boundary pixel), left or right image
  int boundary_index = 0;  // index into the boundary it was found on
  int scale_index = 0;     // 0..4: which of the five scales
  int scale = 0;           // n of that scale, in boundary samples (~1 px of arc each)
  double cost = 0;         // normalised curvature cost r / n at that scale
  double angle_rad = 0;    // curve angle: between p(i-n) - p(i) and p(i+n) - p(i), [0, pi]
  // The boundary turns away from the object here (a reflex corner, interior angle
  // 2 pi - angle_rad); angle_rad alone cannot tell it from a convex one.
  bool concave = false;
  // Column relative to the object's bounding box in its image, [0, 1]: left and right
  // views of one object agree on it where absolute columns differ by the disparity.
  double relative_column = 0;
};

struct StereoMatch {
  int left = 0;           // index into the left features
  int right = 0;          // index into the right features
  double disparity = 0;   // left.x - right.x, pixels (> 0 for a point in front)
  Eigen::Vector3d point;  // triangulated, left camera frame (x right, y down, z forward), m
};

// What one labelled training pair gives a class (Byeon 2010 sec. 3): its colour
// descriptor, the 3D scale D measured from it, and the object's outline in the left
// image (for the contour descriptors of the fused rule). Stored per pair by the model
// store, so a class can be re-measured without the images.
struct StereoExample {
  ColourDescriptor colour;
  // D: max pairwise distance of matched features, m; 0 when the thesis's chain found
  // too few features or matches on this pair (a smooth object).
  double scale_m = 0;
  int matches = 0;  // stereo matches D was measured from
  // The silhouette scale (SilhouetteScale, ours), m; 0 in examples stored before it.
  double silhouette_scale_m = 0;
  // The silhouette scale of the object as its colours find it within the mark
  // (StereoMeasurer::FindInMark), m: what recognition measures, which takes the largest
  // region of the colours. Parts apart from it (a robot's arms beside its body) are in the
  // mark but never in that region. 0: not measured (no mark, no region of the colours in
  // it, examples stored before it).
  double region_silhouette_scale_m = 0;
  std::vector<cv::Point> boundary;  // outer contour of the object, left image
};

// Everything stored of one class for stereo recognition.
struct StereoSignature {
  int64_t class_id = 0;
  std::string class_name;
  std::vector<StereoExample> examples;  // oldest first
};

}  // namespace silhouette
