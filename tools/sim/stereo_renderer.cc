#include "tools/sim/stereo_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "tools/sim/random_streams.h"

namespace silhouette::sim {
namespace {

Status CheckScene(const StereoScene& scene) {
  if (scene.geometry == nullptr) return Status::InvalidArgument("scene.geometry: null");
  const int n = scene.geometry->num_objects();
  if (static_cast<int>(scene.paint.size()) != n) {
    return Status::InvalidArgument("scene.paint: " + std::to_string(scene.paint.size()) +
                                   " entries for " + std::to_string(n) + " objects");
  }
  for (size_t k = 0; k < scene.paint.size(); ++k) {
    const size_t c = scene.paint[k].colours.size();
    if (c < 1 || c > 2) {
      return Status::InvalidArgument("scene.paint[" + std::to_string(k) +
                                     "].colours: " + std::to_string(c) + " colours, need 1 or 2");
    }
    const FlatPaint& paint = scene.paint[k];
    if (!(paint.texture_amplitude >= 0 && paint.texture_amplitude <= 1) ||
        !(paint.texture_cell_m > 0) || !std::isfinite(paint.texture_cell_m)) {
      return Status::InvalidArgument("scene.paint[" + std::to_string(k) +
                                     "]: texture_amplitude must be in [0, 1], texture_cell_m > 0");
    }
  }
  if (scene.target_object < -1 || scene.target_object >= n) {
    return Status::InvalidArgument("scene.target_object: " + std::to_string(scene.target_object) +
                                   " out of [-1, " + std::to_string(n) + ")");
  }
  const Eigen::Matrix3d r = scene.world_from_left_camera.linear();
  if (!scene.world_from_left_camera.matrix().allFinite() || !(r.transpose() * r).isIdentity(1e-6) ||
      r.determinant() < 0) {
    return Status::InvalidArgument("scene.world_from_left_camera: not a rigid pose");
  }
  return Status::Ok();
}

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Runs row(v) for every image row, split over `threads` (interleaved rows: the object
// sits mid-image, so contiguous bands would load one thread).
template <typename RowFn>
void ForEachRow(int rows, int threads, const RowFn& row) {
  if (threads <= 1) {
    for (int v = 0; v < rows; ++v) row(v);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int v = t; v < rows; v += threads) row(v);
    });
  }
  for (std::thread& th : pool) th.join();
}

// Sensor noise of one image row: sigma times the Irwin-Hall sum of four 16-bit uniforms
// of one SplitMix64 draw, centred and scaled to unit variance (bounded at +-3.46
// sigma; a Gaussian to the eye, and far cheaper than std::normal_distribution on the
// 1.8 M values of a pair).
class RowNoise {
 public:
  RowNoise(uint64_t state, double sigma) : state_(state), sigma_(sigma) {}
  double Next() {
    if (sigma_ <= 0) return 0.0;
    state_ += 0x9E3779B97F4A7C15ull;
    const uint64_t bits = SplitMix64(state_);
    const double sum = static_cast<double>((bits & 0xFFFF) + ((bits >> 16) & 0xFFFF) +
                                           ((bits >> 32) & 0xFFFF) + (bits >> 48));
    // Each uniform (k + 0.5) / 65536 has mean 1/2 and variance 1/12: the sum of four has
    // mean 2 and variance 1/3.
    constexpr double kScale = 1.7320508075688772 / 65536.0;  // sqrt(3) / 2^16
    return sigma_ * ((sum + 2.0) * kScale - 2.0 * 1.7320508075688772);
  }

 private:
  uint64_t state_;
  double sigma_;
};

// What one camera sees: colour (before noise), object index, depth along the axis.
struct CameraView {
  Eigen::Isometry3d world_from_camera;
  cv::Mat* bgr = nullptr;        // CV_8UC3, may be null
  cv::Mat* instance = nullptr;   // CV_32SC1, may be null
  cv::Mat* mask = nullptr;       // CV_8UC1, may be null
  cv::Mat* disparity = nullptr;  // CV_32FC1, may be null
  uint64_t noise_stream = 0;
};

// In [-1, 1], fixed per cube of `cell` metres around `p`.
double CellNoise(const Eigen::Vector3d& p, double cell) {
  uint64_t h = 0;
  for (int k = 0; k < 3; ++k) {
    h = SplitMix64(h ^ static_cast<uint64_t>(static_cast<int64_t>(std::floor(p[k] / cell))));
  }
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

Eigen::Vector3d Albedo(const FlatPaint& paint, const Eigen::Vector3d& world_point) {
  Eigen::Vector3d albedo = paint.colours[0];
  if (paint.colours.size() >= 2) {
    const double height = (paint.object_from_world * world_point).z();
    if (height >= paint.split_height_m) albedo = paint.colours[1];
  }
  if (paint.texture_amplitude > 0) {
    albedo *= 1.0 + paint.texture_amplitude * CellNoise(world_point, paint.texture_cell_m);
  }
  return albedo;
}

void RenderView(const StereoRenderer& renderer, const StereoScene& scene, const CameraView& view) {
  const StereoRenderer::Params& p = renderer.params();
  const StereoLight& light = scene.light;
  const Eigen::Vector3d to_light = light.to_light.normalized();
  const Eigen::Vector3d origin = view.world_from_camera.translation();
  const Eigen::Matrix3d rotation = view.world_from_camera.linear();
  const double fb = p.focal_px * p.baseline_m;
  ForEachRow(p.height, ThreadCount(p.threads), [&](int v) {
    // One noise stream per (image, row): the same images for any thread count.
    RowNoise noise(SplitMix64(view.noise_stream ^ SplitMix64(static_cast<uint64_t>(v))),
                   p.noise_sigma);
    for (int u = 0; u < p.width; ++u) {
      const Eigen::Vector3d ray_camera = renderer.PixelRay(u, v);
      const Eigen::Vector3d dir = rotation * ray_camera;
      const std::optional<ExternalGeometry::Hit> hit =
          scene.geometry->Intersect(origin, dir, p.max_distance_m);
      if (view.instance != nullptr) {
        view.instance->at<int32_t>(v, u) = hit ? hit->object + 1 : 0;
      }
      if (view.mask != nullptr) {
        view.mask->at<uint8_t>(v, u) = hit && hit->object == scene.target_object ? 255 : 0;
      }
      if (view.disparity != nullptr) {
        view.disparity->at<float>(v, u) =
            hit ? static_cast<float>(fb / (hit->distance_m * ray_camera.z())) : 0.0f;
      }
      if (view.bgr == nullptr) continue;
      Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
      if (hit) {
        const Eigen::Vector3d point = origin + hit->distance_m * dir;
        Eigen::Vector3d n = hit->normal;
        if (n.dot(dir) > 0) n = -n;  // two-sided: the side facing the camera
        const double shade =
            light.factor * (light.ambient + light.diffuse * std::max(0.0, n.dot(to_light)));
        rgb = shade * Albedo(scene.paint[hit->object], point);
      }
      cv::Vec3b& out = view.bgr->at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) {
        const double value = rgb[c] + noise.Next();
        out[2 - c] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  });
}

}  // namespace

Status StereoRenderer::Params::Validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    return Status::InvalidArgument("StereoRenderer.Params." + field + ": " + why);
  };
  if (width < 2 || height < 2) return bad("width/height", "must be at least 2");
  if (!(focal_px > 0) || !std::isfinite(focal_px)) return bad("focal_px", "must be positive");
  if (!(baseline_m > 0) || !std::isfinite(baseline_m)) {
    return bad("baseline_m", "must be positive");
  }
  if (!(noise_sigma >= 0) || !std::isfinite(noise_sigma)) {
    return bad("noise_sigma", "must be >= 0");
  }
  if (!(max_distance_m > 0)) return bad("max_distance_m", "must be positive");
  if (threads < 0) return bad("threads", "must be >= 0");
  return Status::Ok();
}

StereoCalibration StereoRenderer::calibration() const {
  StereoCalibration c;
  c.fx = c.fy = params_.focal_px;
  c.cx = 0.5 * (params_.width - 1);
  c.cy = 0.5 * (params_.height - 1);
  c.baseline_m = params_.baseline_m;
  c.width = params_.width;
  c.height = params_.height;
  return c;
}

Eigen::Vector3d StereoRenderer::PixelRay(double u, double v) const {
  const double inv_f = 1.0 / params_.focal_px;
  return Eigen::Vector3d((u - 0.5 * (params_.width - 1)) * inv_f,
                         (v - 0.5 * (params_.height - 1)) * inv_f, 1.0)
      .normalized();
}

Result<StereoFrame> StereoRenderer::Render(const StereoScene& scene, uint64_t noise_seed) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckScene(scene));
  const auto start = std::chrono::steady_clock::now();
  StereoFrame frame;
  const cv::Size size(params_.width, params_.height);
  frame.left.create(size, CV_8UC3);
  frame.right.create(size, CV_8UC3);
  frame.left_instance.create(size, CV_32SC1);
  frame.left_mask.create(size, CV_8UC1);
  frame.right_mask.create(size, CV_8UC1);
  frame.left_disparity.create(size, CV_32FC1);
  frame.calibration = calibration();

  CameraView left;
  left.world_from_camera = scene.world_from_left_camera;
  left.bgr = &frame.left;
  left.instance = &frame.left_instance;
  left.mask = &frame.left_mask;
  left.disparity = &frame.left_disparity;
  left.noise_stream = SplitMix64(noise_seed);
  CameraView right;
  right.world_from_camera =
      scene.world_from_left_camera * Eigen::Translation3d(params_.baseline_m, 0.0, 0.0);
  right.bgr = &frame.right;
  right.mask = &frame.right_mask;
  right.noise_stream = SplitMix64(noise_seed ^ 0x5249474854ull);  // "RIGHT"
  RenderView(*this, scene, left);
  RenderView(*this, scene, right);
  frame.render_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

Result<cv::Mat> StereoRenderer::RenderLeftInstances(const StereoScene& scene) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckScene(scene));
  cv::Mat instance(params_.height, params_.width, CV_32SC1);
  CameraView left;
  left.world_from_camera = scene.world_from_left_camera;
  left.instance = &instance;
  RenderView(*this, scene, left);
  return instance;
}

double FocalForHorizontalFov(Angle fov, int width) {
  return 0.5 * width / std::tan(0.5 * fov.radians());
}

cv::Mat1d LeftProjection(const StereoCalibration& c) {
  cv::Mat1d p = cv::Mat1d::zeros(3, 4);
  p(0, 0) = c.fx;
  p(0, 2) = c.cx;
  p(1, 1) = c.fy;
  p(1, 2) = c.cy;
  p(2, 2) = 1.0;
  return p;
}

cv::Mat1d RightProjection(const StereoCalibration& c) {
  cv::Mat1d p = LeftProjection(c);
  p(0, 3) = -c.fx * c.baseline_m;
  return p;
}

Status WriteOpenCvStereoCalibration(const StereoCalibration& calibration, const std::string& path) {
  try {
    cv::FileStorage out(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!out.isOpened()) return Status::Internal(path + ": cannot open for writing");
    out << "image_width" << calibration.width;
    out << "image_height" << calibration.height;
    out << "P1" << cv::Mat(LeftProjection(calibration));
    out << "P2" << cv::Mat(RightProjection(calibration));
    out.release();
  } catch (const cv::Exception& e) {
    return Status::Internal(path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace silhouette::sim
