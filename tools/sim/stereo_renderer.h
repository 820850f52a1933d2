// A calibrated, rectified pinhole stereo rig over the Embree mesh scenes, for the
// evaluation of the stereo pipeline on non-textured objects (Byeon 2010 sec.
// 4.1: 640x480 pairs of single-coloured objects under illumination, occlusion, scale
// and rotation changes). Two identical cameras, parallel, the right one baseline_m along
// the left camera's x axis: the images are rectified by construction (a point's rows
// agree; its disparity is fx B / Z), and StereoCalibration describes them exactly.
//
// Shading (our model; the thesis photographed real objects): every surface is flat-
// painted (FlatPaint: one colour, or two split at a height of the object frame), no
// texture; Lambertian with one directional light plus ambient,
//   pixel = albedo * light.factor * (ambient + diffuse * max(0, n . l)),
// two-sided (the normal turned towards the camera), no shadows, one ray per pixel
// centre (aliased edges), then Gaussian sensor noise. Everything ray-cast through
// EmbreeGeometry (tools/sim/embree_geometry.h), every pixel of both images.
//
// Frames: the left camera's optical frame is x right, y down, z forward (as
// StereoMatch::point); pixel (u, v) is the ray through (u - cx, v - cy, fx) (pixel
// centres at integer coordinates, cx = (width - 1) / 2).
// Immutable after construction: Render() may run on many threads at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_calibration.h"
#include "silhouette/stereo/stereo_types.h"
#include "tools/sim/embree_geometry.h"

namespace silhouette::sim {

// How one placed object is painted: colours[0] below split_height_m (object frame z,
// i.e. height above the object's base), colours[1] (when given) from there up. RGB
// albedo in [0, 255] (the reflectance times 255: a white surface facing the light at
// factor 1 renders 255).
struct FlatPaint {
  std::vector<Rgb> colours = {Rgb(128, 128, 128)};  // 1 or 2
  double split_height_m = 0.0;
  // The object's frame, for the split (identity for one colour).
  Eigen::Isometry3d object_from_world = Eigen::Isometry3d::Identity();
  // A random-noise texture (walls, floors, carpets): the albedo of every world-space
  // cube of texture_cell_m is scaled by 1 + texture_amplitude u, u uniform in [-1, 1]
  // from a hash of the cube (so both views see the same texture). 0: flat paint, as the
  // thesis's non-textured objects are.
  double texture_amplitude = 0.0;
  double texture_cell_m = 0.01;
};

// One directional light plus ambient; `factor` scales both (the illumination
// condition: 100-300 lux as factor 1/3..1, Byeon sec. 4.1).
struct StereoLight {
  // World-frame direction towards the light (normalised when used).
  Eigen::Vector3d to_light = Eigen::Vector3d(-0.8, 0.4, 0.6);
  // ambient + diffuse = 1: a surface facing the light at factor 1 shows its albedo.
  // 0.3 keeps faces turned away from the light readable as their colour.
  double ambient = 0.3;
  double diffuse = 0.7;
  double factor = 1.0;
};

struct StereoScene {
  std::shared_ptr<const EmbreeGeometry> geometry;
  std::vector<FlatPaint> paint;  // one per geometry object
  // World from the left camera's optical frame (rigid).
  Eigen::Isometry3d world_from_left_camera = Eigen::Isometry3d::Identity();
  StereoLight light;
  // Geometry object whose pixels make the masks; -1: none (empty masks).
  int target_object = -1;
};

// One rendered pair with its ground truth.
struct StereoFrame {
  cv::Mat left, right;  // CV_8UC3 BGR
  // CV_32SC1: 1 + the geometry object seen at each left pixel (as the scanner's
  // instance ids), 0 where the ray meets nothing.
  cv::Mat left_instance;
  cv::Mat left_mask, right_mask;  // CV_8UC1: 255 where the target object is seen
  // CV_32FC1: fx B / Z of the surface seen at each left pixel (Z along the optical
  // axis), 0 where the ray meets nothing.
  cv::Mat left_disparity;
  StereoCalibration calibration;
  double render_seconds = 0.0;  // wall time of both images (for reports)
};

class StereoRenderer {
 public:
  struct Params {
    // Kinect-class VGA: the thesis's image size (sec. 4.1), fx = fy = 525 px (a 62.7 deg
    // horizontal field of view; FocalForHorizontalFov gives others).
    int width = 640;
    int height = 480;
    double focal_px = 525.0;
    // The target is stated for a 12 cm baseline (Bumblebee2-class rigs).
    double baseline_m = 0.12;
    // Sensor noise, grey levels (sigma of independent Gaussian noise per channel): a
    // few levels, like a webcam in a lit room; 0 gives noiseless images.
    double noise_sigma = 2.0;
    // Rays stop here; 0 disparity beyond (a scene with walls never gets there).
    double max_distance_m = 100.0;
    // Render threads (rows split between them); 0 = every core. 1 by default: the
    // evaluations run samples in parallel themselves.
    int threads = 1;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit StereoRenderer(const Params& params) : params_(params) {}

  // fx = fy = focal_px, cx = (width - 1) / 2, cy = (height - 1) / 2, baseline_m, size.
  StereoCalibration calibration() const;
  const Params& params() const { return params_; }

  // Both images and the ground truth. `noise_seed` fixes the noise (same scene and
  // seed: identical images, for any thread count). InvalidArgument for bad Params, a
  // null geometry, paint not one per object (or a paint without 1-2 colours), a target
  // out of range or a non-rigid camera pose.
  Result<StereoFrame> Render(const StereoScene& scene, uint64_t noise_seed) const;
  // Only the left instance image of Render (no shading, no right image): half the
  // rays, for the ground truth of a scene variant (e.g. before an occluder is added).
  Result<cv::Mat> RenderLeftInstances(const StereoScene& scene) const;

  // The unit ray of pixel (u, v) in the camera's optical frame.
  Eigen::Vector3d PixelRay(double u, double v) const;

 private:
  Params params_;
};

// The focal length (px) giving a horizontal field of view `fov` over `width` pixels.
double FocalForHorizontalFov(Angle fov, int width);

// The projection matrices of `calibration` in OpenCV's stereoRectify convention:
// P1 = [fx 0 cx 0; 0 fy cy 0; 0 0 1 0], P2 = P1 with P2(0, 3) = -fx B.
cv::Mat1d LeftProjection(const StereoCalibration& calibration);
cv::Mat1d RightProjection(const StereoCalibration& calibration);
// OpenCV FileStorage YAML with P1, P2, image_width, image_height (what
// ParseOpenCvStereoCalibration reads). Internal when the file cannot be written.
Status WriteOpenCvStereoCalibration(const StereoCalibration& calibration, const std::string& path);

}  // namespace silhouette::sim
