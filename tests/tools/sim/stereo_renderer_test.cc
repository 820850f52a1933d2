// The stereo renderer (tools/sim/stereo_renderer.h) on generated boxes: projection size
// and position against the pinhole model, disparity against fx B / Z, the mask against
// the box, Lambertian shading against its formula, noise determinism; the calibration
// file read back by the library's parser; the exact mesh diameter (mesh_extent.h)
// against brute force; the condition steps (stereo_conditions.h).
#include "tools/sim/stereo_renderer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>

#include "silhouette/stereo/stereo_calibration.h"
#include "tools/sim/mesh_extent.h"
#include "tools/sim/stereo_conditions.h"
#include "tools/sim/triangle_mesh.h"

namespace silhouette::sim {
namespace {

// World = the left camera's optical frame (x right, y down, z forward).
StereoScene SceneOf(std::vector<MeshInstance> instances, std::vector<FlatPaint> paint) {
  StereoScene scene;
  Result<std::shared_ptr<const EmbreeGeometry>> geometry = EmbreeGeometry::Build(instances);
  EXPECT_TRUE(geometry.ok()) << geometry.status().ToString();
  scene.geometry = *geometry;
  scene.paint = std::move(paint);
  scene.target_object = 0;
  return scene;
}

MeshInstance BoxAt(const Eigen::Vector3d& half, const Eigen::Vector3d& centre,
                   const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  pose.linear() = rotation;
  pose.translation() = centre;
  return {std::make_shared<const TriangleMesh>(MakeBoxMesh(half)), pose, "box"};
}

FlatPaint Paint(const Rgb& rgb) {
  FlatPaint p;
  p.colours = {rgb};
  return p;
}

StereoRenderer Noiseless() {
  StereoRenderer::Params p;
  p.noise_sigma = 0.0;
  return StereoRenderer(p);
}

// Mean column of the mask's pixels in row v (sub-pixel position of a symmetric blob).
double MeanColumn(const cv::Mat& mask, int v) {
  double sum = 0;
  int n = 0;
  for (int u = 0; u < mask.cols; ++u) {
    if (mask.at<uint8_t>(v, u)) {
      sum += u;
      ++n;
    }
  }
  return n > 0 ? sum / n : NAN;
}

TEST(StereoRendererTest, BoxProjectsToItsPinholeSizeAndDisparity) {
  // A box 0.5 m wide, 0.3 m high, its front face 2 m ahead, centred on the left camera:
  // both cameras (x = 0 and x = B = 0.12, within the box's x range) see only the front.
  const double hx = 0.25, hy = 0.15, hz = 0.1, z_front = 2.0;
  StereoScene scene =
      SceneOf({BoxAt({hx, hy, hz}, {0, 0, z_front + hz})}, {Paint(Rgb(200, 50, 50))});
  const StereoRenderer renderer = Noiseless();
  Result<StereoFrame> frame = renderer.Render(scene, 1);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  const StereoCalibration c = frame->calibration;
  EXPECT_EQ(c.fx, 525.0);
  EXPECT_EQ(c.cx, 319.5);
  EXPECT_EQ(c.cy, 239.5);
  EXPECT_EQ(c.baseline_m, 0.12);
  ASSERT_EQ(frame->left.size(), cv::Size(640, 480));
  ASSERT_EQ(frame->left.type(), CV_8UC3);
  ASSERT_EQ(frame->left_mask.type(), CV_8UC1);

  // Projection: u in cx +- fx hx / z, v in cy +- fy hy / z.
  const double u0 = c.cx - c.fx * hx / z_front, u1 = c.cx + c.fx * hx / z_front;
  const double v0 = c.cy - c.fy * hy / z_front, v1 = c.cy + c.fy * hy / z_front;
  cv::Rect box = cv::boundingRect(frame->left_mask);
  EXPECT_NEAR(box.x, u0, 1.0);
  EXPECT_NEAR(box.x + box.width - 1, u1, 1.0);
  EXPECT_NEAR(box.y, v0, 1.0);
  EXPECT_NEAR(box.y + box.height - 1, v1, 1.0);
  EXPECT_NEAR(box.width, u1 - u0, 1.0);

  // The mask is the box: every pixel centre half a pixel inside the projection is set,
  // every one half a pixel outside is not.
  int wrong = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const bool inside = u > u0 + 0.5 && u < u1 - 0.5 && v > v0 + 0.5 && v < v1 - 0.5;
      const bool outside = u < u0 - 0.5 || u > u1 + 0.5 || v < v0 - 0.5 || v > v1 + 0.5;
      const bool set = frame->left_mask.at<uint8_t>(v, u) != 0;
      if ((inside && !set) || (outside && set)) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
  // Instance ids: 1 on the box, 0 (nothing) elsewhere.
  EXPECT_EQ(frame->left_instance.at<int32_t>(240, 320), 1);
  EXPECT_EQ(frame->left_instance.at<int32_t>(5, 5), 0);

  // Disparity: the ground truth and the shift of the mask between the images.
  const double disparity = c.fx * c.baseline_m / z_front;  // 31.5 px
  EXPECT_NEAR(frame->left_disparity.at<float>(240, 320), disparity, 1e-3);
  EXPECT_EQ(frame->left_disparity.at<float>(5, 5), 0.0f);
  for (int v : {220, 240, 258}) {
    EXPECT_NEAR(MeanColumn(frame->left_mask, v) - MeanColumn(frame->right_mask, v), disparity, 0.5)
        << "row " << v;
  }
  // Rectified: the rows the box covers agree.
  const cv::Rect right_box = cv::boundingRect(frame->right_mask);
  EXPECT_EQ(right_box.y, box.y);
  EXPECT_EQ(right_box.height, box.height);
}

TEST(StereoRendererTest, LambertianShadingFollowsTheAngleToTheLight) {
  // A cube turned 45 deg about the vertical (camera y) axis shows two faces, normals
  // n1 = (-s, 0, -s) (left face) and n2 = (s, 0, -s). The light along n1 lights the left
  // face fully and the right one not at all (ambient only); a light between n1 and the
  // view axis lights the left face more than the right, by the cosine law.
  const double s = std::sqrt(0.5);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()).matrix();
  const Rgb albedo(200, 160, 100);
  StereoScene scene = SceneOf({BoxAt({0.2, 0.2, 0.2}, {0, 0, 2.0}, turn)}, {Paint(albedo)});
  const StereoRenderer renderer = Noiseless();
  const int v = 240;
  const int u_left = 300, u_right = 340;  // either side of the front edge at u = 319.5
  auto pixel = [&](const cv::Mat& image, int u) {
    const cv::Vec3b b = image.at<cv::Vec3b>(v, u);
    return Rgb(b[2], b[1], b[0]);
  };
  for (const Eigen::Vector3d& to_light :
       {Eigen::Vector3d(-s, 0, -s), Eigen::Vector3d(-0.3, -0.2, -1.0)}) {
    scene.light.to_light = to_light;
    Result<StereoFrame> frame = renderer.Render(scene, 1);
    ASSERT_TRUE(frame.ok());
    ASSERT_EQ(frame->left_instance.at<int32_t>(v, u_left), 1);
    ASSERT_EQ(frame->left_instance.at<int32_t>(v, u_right), 1);
    const Eigen::Vector3d l = to_light.normalized();
    const double cos1 = std::max(0.0, Eigen::Vector3d(-s, 0, -s).dot(l));
    const double cos2 = std::max(0.0, Eigen::Vector3d(s, 0, -s).dot(l));
    const Rgb lit = pixel(frame->left, u_left), oblique = pixel(frame->left, u_right);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(lit[k], albedo[k] * (0.3 + 0.7 * cos1), 0.51);
      EXPECT_NEAR(oblique[k], albedo[k] * (0.3 + 0.7 * cos2), 0.51);
      EXPECT_GT(lit[k], oblique[k] + 10);
    }
  }
  // The light factor scales everything.
  scene.light.to_light = Eigen::Vector3d(-s, 0, -s);
  scene.light.factor = 0.5;
  Result<StereoFrame> dim = renderer.Render(scene, 1);
  ASSERT_TRUE(dim.ok());
  EXPECT_NEAR(pixel(dim->left, u_left)[0], 0.5 * albedo[0], 0.51);
}

TEST(StereoRendererTest, TwoColoursSplitAtTheObjectFrameHeight) {
  // A box standing in front (y down in this world): paint below / above object-frame
  // z = 0 of a frame whose z points up (-y).
  StereoScene scene = SceneOf({BoxAt({0.3, 0.3, 0.1}, {0, 0, 2.0})}, {Paint(Rgb(0, 0, 0))});
  FlatPaint& paint = scene.paint[0];
  paint.colours = {Rgb(200, 0, 0), Rgb(0, 0, 200)};
  paint.split_height_m = 0.0;
  Eigen::Isometry3d object_from_world = Eigen::Isometry3d::Identity();
  object_from_world.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // z_obj = -y_world
  paint.object_from_world = object_from_world;
  scene.light.to_light = Eigen::Vector3d(0, 0, -1);
  Result<StereoFrame> frame = Noiseless().Render(scene, 1);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->left.at<cv::Vec3b>(300, 320), cv::Vec3b(0, 0, 200));  // below: red (BGR)
  EXPECT_EQ(frame->left.at<cv::Vec3b>(180, 320), cv::Vec3b(200, 0, 0));  // above: blue
}

TEST(StereoRendererTest, NoiseIsSeededAndIndependentOfThreads) {
  StereoScene scene =
      SceneOf({BoxAt({0.3, 0.2, 0.1}, {0.1, 0, 1.5}), BoxAt({5, 5, 0.1}, {0, 0, 4})},
              {Paint(Rgb(50, 120, 200)), Paint(Rgb(128, 128, 128))});
  StereoRenderer::Params p;
  p.noise_sigma = 2.0;
  Result<StereoFrame> a = StereoRenderer(p).Render(scene, 7);
  p.threads = 2;
  Result<StereoFrame> b = StereoRenderer(p).Render(scene, 7);
  Result<StereoFrame> c = StereoRenderer(p).Render(scene, 8);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(cv::norm(a->left, b->left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a->right, b->right, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a->left, c->left, cv::NORM_L1), 0.0);
  // The noise has about the asked sigma on the flat wall (one grey level of rounding
  // aside): compare a noisy and a noiseless render.
  p.noise_sigma = 0.0;
  Result<StereoFrame> clean = StereoRenderer(p).Render(scene, 7);
  ASSERT_TRUE(clean.ok());
  cv::Mat diff;
  cv::subtract(a->left, clean->left, diff, cv::noArray(), CV_64FC3);
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff.reshape(1), mean, stddev);
  // The noiseless image's rounding (values x.4 on these surfaces) shifts the mean.
  EXPECT_NEAR(mean[0], 0.0, 0.5);
  EXPECT_NEAR(stddev[0], 2.0, 0.15);
}

TEST(StereoRendererTest, BadInputGetsAStatus) {
  StereoScene scene = SceneOf({BoxAt({0.3, 0.2, 0.1}, {0, 0, 1.5})}, {Paint(Rgb(50, 120, 200))});
  const StereoRenderer renderer = Noiseless();
  StereoScene no_paint = scene;
  no_paint.paint.clear();
  EXPECT_EQ(renderer.Render(no_paint, 1).status().code(), StatusCode::kInvalidArgument);
  StereoScene bad_target = scene;
  bad_target.target_object = 3;
  EXPECT_EQ(renderer.Render(bad_target, 1).status().code(), StatusCode::kInvalidArgument);
  StereoScene scaled = scene;
  scaled.world_from_left_camera.linear() *= 2.0;
  EXPECT_EQ(renderer.Render(scaled, 1).status().code(), StatusCode::kInvalidArgument);
  StereoScene no_geometry = scene;
  no_geometry.geometry = nullptr;
  EXPECT_EQ(renderer.Render(no_geometry, 1).status().code(), StatusCode::kInvalidArgument);
  StereoRenderer::Params p;
  p.baseline_m = 0;
  const Status st = StereoRenderer(p).Render(scene, 1).status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("baseline_m"), std::string::npos) << st.message();
}

TEST(StereoRendererTest, CalibrationFileReadsBackThroughTheLibraryParser) {
  StereoRenderer::Params p;
  p.baseline_m = 0.09;
  p.focal_px = FocalForHorizontalFov(Degrees(60), 640);
  EXPECT_NEAR(p.focal_px, 320.0 / std::tan(M_PI / 6), 1e-9);
  const StereoCalibration written = StereoRenderer(p).calibration();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("silhouette_stereo_calib_" + std::to_string(::getpid()) + ".yml"))
                               .string();
  ASSERT_TRUE(WriteOpenCvStereoCalibration(written, path).ok());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(path);
  Result<StereoCalibration> read = ParseOpenCvStereoCalibration(text.str());
  ASSERT_TRUE(read.ok()) << read.status().ToString() << "\n" << text.str();
  EXPECT_NEAR(read->fx, written.fx, 1e-9);
  EXPECT_NEAR(read->fy, written.fy, 1e-9);
  EXPECT_NEAR(read->cx, written.cx, 1e-9);
  EXPECT_NEAR(read->cy, written.cy, 1e-9);
  EXPECT_NEAR(read->baseline_m, 0.09, 1e-12);
  EXPECT_EQ(read->width, 640);
  EXPECT_EQ(read->height, 480);
}

TEST(MeshExtentTest, MaxVertexDistanceIsExact) {
  EXPECT_NEAR(MaxVertexDistance(MakeBoxMesh({0.5, 1.0, 1.5})), std::sqrt(1 + 4 + 9), 1e-12);
  EXPECT_EQ(MaxVertexDistance(TriangleMesh{}), 0.0);
  // Random clouds (a round one, the hard case for the pruning, and a flat one) against
  // brute force; vertices no triangle uses do not count.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const Eigen::Vector3d& stretch : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(3, 1, 0.1)}) {
    TriangleMesh mesh;
    for (int i = 0; i < 1500; ++i) {
      mesh.vertices.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng))
                                  .normalized()
                                  .cwiseProduct(stretch * (0.9 + 0.1 * std::abs(g(rng)))));
    }
    for (int i = 0; i + 2 < 1500; i += 3) mesh.triangles.emplace_back(i, i + 1, i + 2);
    mesh.vertices.push_back(Eigen::Vector3d(100, 0, 0));  // unused
    double brute = 0;
    for (int i = 0; i < 1500; ++i) {
      for (int j = i + 1; j < 1500; ++j) {
        brute = std::max(brute, (mesh.vertices[i] - mesh.vertices[j]).norm());
      }
    }
    EXPECT_DOUBLE_EQ(MaxVertexDistance(mesh), brute);
  }
}

TEST(StereoConditionsTest, ExtendedConditionsSpanTheirRanges) {
  const std::vector<StereoCondition> conditions = ExtendedStereoConditions();
  ASSERT_EQ(conditions.size(), 4u);
  const auto step = [](StereoCondition c, int k) { return *StereoConditions::Step(c, k); };
  EXPECT_NEAR(step(StereoCondition::kWideLight, 0).light_factor, 0.1, 1e-12);       // 30 lux
  EXPECT_NEAR(step(StereoCondition::kWideLight, 9).light_factor, 10.0 / 3, 1e-12);  // 1000
  EXPECT_NEAR(step(StereoCondition::kHeavyOcclusion, 0).occlusion_fraction, 0.22, 1e-12);
  EXPECT_NEAR(step(StereoCondition::kHeavyOcclusion, 9).occlusion_fraction, 0.40, 1e-12);
  EXPECT_NEAR(step(StereoCondition::kSmall, 0).scale, 0.5, 1e-12);
  EXPECT_NEAR(step(StereoCondition::kSmall, 9).scale, 0.2, 1e-12);
  EXPECT_NEAR(step(StereoCondition::kClose, 0).scale, 2.0, 1e-12);
  EXPECT_NEAR(step(StereoCondition::kClose, 9).scale, 4.0, 1e-12);
  for (StereoCondition c : conditions) {
    EXPECT_EQ(*ParseStereoCondition(StereoConditionName(c)), c);
    for (int k = 1; k < 10; ++k) {
      const StereoConditions a = step(c, k - 1), b = step(c, k);
      // Each step moves its one value on, monotonically.
      EXPECT_TRUE(a.light_factor < b.light_factor || a.occlusion_fraction < b.occlusion_fraction ||
                  (c == StereoCondition::kSmall ? a.scale > b.scale : a.scale < b.scale))
          << StereoConditionName(c) << " step " << k;
    }
  }
}

TEST(StereoConditionsTest, TenDistinctStepsInTheThesisRanges) {
  const std::vector<StereoCondition> conditions = ThesisStereoConditions();
  ASSERT_EQ(conditions.size(), 5u);
  for (StereoCondition condition : conditions) {
    const std::vector<StereoConditions> steps = StereoConditions::Steps(condition);
    ASSERT_EQ(steps.size(), 10u) << StereoConditionName(condition);
    std::set<double> values;
    for (int k = 0; k < 10; ++k) {
      const StereoConditions& s = steps[k];
      EXPECT_EQ(s.condition, condition);
      EXPECT_EQ(s.step, k);
      // Only the condition's own value moves.
      int moved = (s.light_factor != 1.0) + (s.occlusion_fraction != 0.0) + (s.scale != 1.0) +
                  (s.roll.radians() != 0.0) + (s.yaw.radians() != 0.0);
      EXPECT_LE(moved, 1);
      switch (condition) {
        case StereoCondition::kIllumination:
          EXPECT_GE(s.light_factor, 1.0 / 3.0 - 1e-12);
          EXPECT_LE(s.light_factor, 1.0 + 1e-12);
          values.insert(s.light_factor);
          break;
        case StereoCondition::kOcclusion:
          EXPECT_GT(s.occlusion_fraction, 0.0);
          EXPECT_LE(s.occlusion_fraction, 0.2 + 1e-12);
          values.insert(s.occlusion_fraction);
          break;
        case StereoCondition::kScale:
          EXPECT_GE(s.scale, 0.5 - 1e-12);
          EXPECT_LE(s.scale, 2.0 + 1e-12);
          values.insert(s.scale);
          break;
        case StereoCondition::kRoll:
          EXPECT_GE(s.roll.degrees(), -180.0 - 1e-9);
          EXPECT_LE(s.roll.degrees(), 180.0 + 1e-9);
          values.insert(std::remainder(s.roll.degrees(), 360.0));  // distinct as turns
          break;
        case StereoCondition::kYaw:
          EXPECT_GE(s.yaw.degrees(), -30.0 - 1e-9);
          EXPECT_LE(s.yaw.degrees(), 30.0 + 1e-9);
          values.insert(s.yaw.degrees());
          break;
        case StereoCondition::kBase:
        case StereoCondition::kWideLight:
        case StereoCondition::kHeavyOcclusion:
        case StereoCondition::kSmall:
        case StereoCondition::kClose:
          break;
      }
    }
    EXPECT_EQ(values.size(), 10u) << StereoConditionName(condition);
  }
  // The ends of the ranges.
  EXPECT_NEAR(StereoConditions::Step(StereoCondition::kIllumination, 0)->light_factor, 1.0 / 3,
              1e-12);
  EXPECT_NEAR(StereoConditions::Step(StereoCondition::kScale, 9)->scale, 2.0, 1e-12);
  EXPECT_NEAR(StereoConditions::Step(StereoCondition::kYaw, 0)->yaw.degrees(), -30.0, 1e-9);
  EXPECT_NEAR(StereoConditions::Step(StereoCondition::kOcclusion, 9)->occlusion_fraction, 0.2,
              1e-12);
  EXPECT_EQ(StereoConditions::Steps(StereoCondition::kBase).size(), 1u);
  EXPECT_EQ(StereoConditions::Step(StereoCondition::kRoll, 10).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(StereoConditions::Step(StereoCondition::kBase, 1).status().code(),
            StatusCode::kInvalidArgument);
  for (StereoCondition c : conditions) EXPECT_EQ(*ParseStereoCondition(StereoConditionName(c)), c);
  EXPECT_EQ(ParseStereoCondition("rotation").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette::sim
