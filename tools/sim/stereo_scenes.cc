#include "tools/sim/stereo_scenes.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "silhouette/stereo/colour/shaded_match.h"
#include "tools/sim/mesh_extent.h"
#include "tools/sim/random_streams.h"
#include "tools/sim/triangle_mesh.h"

namespace silhouette::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Stream purposes of the seed (random_streams.h): the room stays when the clutter
// draws change.
enum : uint64_t {
  kColourStream = 1,
  kDistractorStream = 2,
  kRectangleStream = 3,
  kOccluderStream = 4,
  kNoiseStream = 5,
};

// FNV-1a: a hash of a name that is the same on every platform (std::hash is not).
uint64_t NameHash(const std::string& name) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (const unsigned char c : name) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

template <typename T>
const T& Pick(std::mt19937_64& rng, const std::vector<T>& items) {
  return items[std::uniform_int_distribution<size_t>(0, items.size() - 1)(rng)];
}

FlatPaint FlatPaintOf(const Rgb& colour) {
  FlatPaint flat;
  flat.colours = {colour};
  return flat;
}

// The instances and paint of a scene under construction.
struct SceneParts {
  std::vector<MeshInstance> instances;
  std::vector<FlatPaint> paint;

  void Add(std::shared_ptr<const TriangleMesh> mesh, const Eigen::Isometry3d& world_from_object,
           const std::string& class_name, FlatPaint flat) {
    flat.object_from_world = world_from_object.inverse();
    instances.push_back({std::move(mesh), Eigen::Affine3d(world_from_object.matrix()), class_name});
    paint.push_back(std::move(flat));
  }
  // The axis-aligned box [lo, hi] painted `flat`.
  void AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const FlatPaint& flat,
              const std::string& class_name) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = 0.5 * (lo + hi);
    Add(std::make_shared<const TriangleMesh>(MakeBoxMesh(0.5 * (hi - lo))), pose, class_name, flat);
  }
};

Eigen::Isometry3d UprightPose(const Eigen::Vector3d& base, double heading_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = base;
  return pose;
}

// The largest of a model's width and height (catalogue sizes; a missing width, the
// robot's, counts as 0).
double FrontalExtent(const MeshModel& model) {
  return std::max(model.size_m.y(), model.size_m.z());
}

Status CheckObject(const StereoObject& object) {
  if (object.colours.empty() || object.colours.size() > 2) {
    return Status::InvalidArgument("StereoObject " + object.name + ".colours: need 1 or 2, got " +
                                   std::to_string(object.colours.size()));
  }
  for (const Rgb& c : object.colours) {
    if (!c.allFinite() || (c.array() < 0).any() || (c.array() > 255).any()) {
      return Status::InvalidArgument("StereoObject " + object.name +
                                     ".colours: components must be in [0, 255]");
    }
  }
  if (!(object.split_height_fraction >= 0 && object.split_height_fraction <= 1)) {
    return Status::InvalidArgument("StereoObject " + object.name +
                                   ".split_height_fraction: must be in [0, 1]");
  }
  return Status::Ok();
}

// The board of the occlusion condition is the slab x in [x0, x1] of the half-space
// n . p >= offset, n a unit normal across the viewing direction (n.x = 0). A straight
// ray meets it before the object when n . p >= offset at x0 or at x1 (n . p is linear
// along the ray), so the offset hiding `fraction` of the object's left rays is a
// quantile of max(n . p(x0), n . p(x1)) over them; a board of finite width must reach
// past the largest of them. (With a vertical edge all rays of an
// image column tie: the edge leans, so the share can be met to a pixel.)
struct OccluderPlacement {
  double offset;     // n . p of the board's inner edge
  double max_reach;  // the largest n . p an object ray reaches: the board must pass it
};
OccluderPlacement PlaceOccluder(const std::vector<Eigen::Vector3d>& dirs,
                                const Eigen::Vector3d& origin, double x0, double x1,
                                const Eigen::Vector3d& n, double fraction) {
  std::vector<double> reach;
  reach.reserve(dirs.size());
  for (const Eigen::Vector3d& d : dirs) {
    const Eigen::Vector3d p0 = origin + d * ((x0 - origin.x()) / d.x());
    const Eigen::Vector3d p1 = origin + d * ((x1 - origin.x()) / d.x());
    reach.push_back(std::max(n.dot(p0), n.dot(p1)));
  }
  std::sort(reach.begin(), reach.end(), std::greater<double>());
  // Rounded down: the share never exceeds the asked one (the thesis's 20 % at most).
  const size_t k =
      std::min(reach.size() - 1, static_cast<size_t>(std::floor(fraction * reach.size())));
  // Between the k-th and (k+1)-th reach: k rays blocked.
  return {k == 0 ? reach[0] + 1e-4 : 0.5 * (reach[k - 1] + reach[k]), reach[0]};
}

// Height of the rig's centre above the object's base: the middle of the object's
// height, but never lower than half the baseline plus 2 cm, so the cameras of a rig
// rolled by 90 deg stay above the floor (the cup's middle is 5 cm up).
double RigHeight(double height, double baseline) {
  return std::max(0.5 * height, 0.5 * baseline + 0.02);
}

bool TouchesBorder(const cv::Mat& mask) {
  const int w = mask.cols, h = mask.rows;
  return cv::countNonZero(mask.row(0)) > 0 || cv::countNonZero(mask.row(h - 1)) > 0 ||
         cv::countNonZero(mask.col(0)) > 0 || cv::countNonZero(mask.col(w - 1)) > 0;
}

}  // namespace

const std::vector<StereoObject>& StereoObjects(StereoSplit split) {
  // Development: the objects the pipeline was built and tuned on.
  static const std::vector<StereoObject> development = {
      {"cup", "cup/KatorLegaz__coffee-mug/coffee-mug.obj", {Rgb(200, 40, 40)}, 0.5},
      {"bottle",
       "bottle/KatorLegaz__red-wine-bottle-01/red-wine-bottle-01.obj",
       {Rgb(40, 120, 60), Rgb(230, 200, 60)},
       0.78},
      {"lamp",
       "lamp/KatorLegaz__pedestal-vase-lamp/pedestal-vase-lamp.obj",
       {Rgb(60, 80, 170), Rgb(240, 225, 170)},
       0.55},
      {"tv", "monitor_tv/BlendSwap-CC-0__led_tv/led_tv.obj", {Rgb(35, 35, 42)}, 0.5},
      {"chair", "chair/KatorLegaz__dining-chair/dining-chair.obj", {Rgb(50, 90, 180)}, 0.5},
      {"table",
       "table/Scopia__white_kitchen_table/white_kitchen_table.obj",
       {Rgb(160, 105, 55)},
       0.5},
      {"desk",
       "desk/Scopia__kids_wooden_desk/kids_wooden_desk.obj",
       {Rgb(70, 70, 75), Rgb(235, 235, 235)},
       0.9},
      {"door", "door/Scopia__door/door.obj", {Rgb(160, 105, 55)}, 0.5},
      {"bookshelf", "bookshelf/BlendSwap-CC-0__shelves/shelves.obj", {Rgb(215, 215, 205)}, 0.5},
      {"person",
       "person/Reallusion__boyStanding/boyStanding.obj",
       {Rgb(50, 60, 110), Rgb(210, 90, 40)},
       0.52},
      {"robot", "robot/RobotExpressive_bindpose.obj", {Rgb(230, 190, 40), Rgb(80, 80, 88)}, 0.72},
  };
  // Test: other instances of the same classes, in other colours (more of them
  // unsaturated: white, grey, black), never looked at while tuning. The catalogue has
  // one robot, so the test robot is the same mesh in other colours.
  static const std::vector<StereoObject> test = {
      {"cup", "cup/Scopia__cup/cup.obj", {Rgb(235, 235, 228)}, 0.5},
      {"bottle",
       "bottle/BlendSwap-CC-BY__beer_bottle/beer_bottle.obj",
       {Rgb(110, 60, 25), Rgb(200, 185, 140)},
       0.8},
      {"lamp",
       "lamp/Scopia__desk_lamp1/desk_lamp1.obj",
       {Rgb(30, 30, 32), Rgb(165, 165, 170)},
       0.5},
      {"tv", "monitor_tv/Scopia__tv/tv.obj", {Rgb(25, 25, 28)}, 0.5},
      {"chair", "chair/Scopia__chair4/chair4.obj", {Rgb(120, 80, 50)}, 0.5},
      {"table", "table/KatorLegaz__cafe-table/cafe-table.obj", {Rgb(190, 190, 195)}, 0.5},
      {"desk", "desk/BlendSwap-CC-BY__simpleDesk/simpleDesk.obj", {Rgb(225, 215, 190)}, 0.5},
      {"door", "door/KatorLegaz__exterior-door-02/exterior-door-02.obj", {Rgb(240, 240, 235)}, 0.5},
      {"bookshelf",
       "bookshelf/KatorLegaz__utility-shelving/utility-shelving.obj",
       {Rgb(90, 95, 100)},
       0.5},
      {"person",
       "person/Reallusion__girlStanding/girlStanding.obj",
       {Rgb(40, 40, 60), Rgb(180, 40, 60)},
       0.5},
      {"robot", "robot/RobotExpressive_bindpose.obj", {Rgb(200, 200, 205), Rgb(40, 90, 160)}, 0.72},
  };
  return split == StereoSplit::kTest ? test : development;
}

const StereoObject* FindStereoObject(const std::string& name, StereoSplit split) {
  for (const StereoObject& o : StereoObjects(split)) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

const char* StereoSplitName(StereoSplit split) {
  return split == StereoSplit::kTest ? "test" : "development";
}

Status StereoSceneParams::Validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    return Status::InvalidArgument("StereoSceneParams." + field + ": " + why);
  };
  if (!(base_fill > 0 && base_fill <= 1)) return bad("base_fill", "must be in (0, 1]");
  if (!(roll_fill > 0 && roll_fill <= 1)) return bad("roll_fill", "must be in (0, 1]");
  if (!(min_base_distance_m > 0)) return bad("min_base_distance_m", "must be positive");
  if (!(max_base_distance_m >= min_base_distance_m)) {
    return bad("max_base_distance_m", "must be >= min_base_distance_m");
  }
  if (!(max_disparity_width_fraction > 0)) {
    return bad("max_disparity_width_fraction", "must be positive");
  }
  if (!(min_wall_gap_m > 0)) return bad("min_wall_gap_m", "must be positive");
  if (!(wall_gap_fraction >= 0)) return bad("wall_gap_fraction", "must be >= 0");
  if (min_distractors < 0 || max_distractors < min_distractors) {
    return bad("min_distractors/max_distractors", "need 0 <= min <= max");
  }
  if (!(distractor_min_size_ratio > 0 && distractor_max_size_ratio >= distractor_min_size_ratio)) {
    return bad("distractor_min_size_ratio/distractor_max_size_ratio", "need 0 < min <= max");
  }
  if (max_wall_rectangles < 0) return bad("max_wall_rectangles", "must be >= 0");
  if (!(wall_max_saturation >= 0 && wall_max_saturation <= 1)) {
    return bad("wall_max_saturation", "must be in [0, 1]");
  }
  if (!(min_value >= 0 && max_value >= min_value && max_value <= 1)) {
    return bad("min_value/max_value", "need 0 <= min <= max <= 1");
  }
  if (!(object_shade_probability >= 0 && object_shade_probability <= 1)) {
    return bad("object_shade_probability", "must be in [0, 1]");
  }
  if (!(shade_jitter >= 0 && shade_jitter <= 255))
    return bad("shade_jitter", "must be in [0, 255]");
  if (!(min_texture_amplitude >= 0 && max_texture_amplitude >= min_texture_amplitude &&
        max_texture_amplitude <= 1)) {
    return bad("min_texture_amplitude/max_texture_amplitude", "need 0 <= min <= max <= 1");
  }
  if (!(texture_cell_m > 0)) return bad("texture_cell_m", "must be positive");
  if (!(min_background_colour_distance >= 0)) {
    return bad("min_background_colour_distance", "must be >= 0");
  }
  if (!(min_background_colour_angle_deg >= 0 && min_background_colour_angle_deg < 90)) {
    return bad("min_background_colour_angle_deg", "must be in [0, 90)");
  }
  if (!(shade_min > 0 && shade_max >= shade_min)) {
    return bad("shade_min/shade_max", "need 0 < min <= max");
  }
  if (!(occluder_depth_fraction > 0 && occluder_depth_fraction < 1)) {
    return bad("occluder_depth_fraction", "must be in (0, 1)");
  }
  if (!(occluder_lean.degrees() >= 0 && occluder_lean.degrees() <= 60)) {
    return bad("occluder_lean", "must be in [0, 60] deg");
  }
  if (!light.to_light.allFinite() || light.to_light.norm() < 1e-9) {
    return bad("light.to_light", "must be a finite non-zero vector");
  }
  if (!(light.ambient >= 0 && light.diffuse >= 0)) {
    return bad("light.ambient/diffuse", "must be >= 0");
  }
  return embree.Validate();
}

double StereoBaseDistance(const TriangleMesh& mesh, const StereoCalibration& calibration,
                          const StereoSceneParams& params) {
  const Eigen::AlignedBox3d box = mesh.Bounds();
  if (box.isEmpty()) return params.min_base_distance_m;
  const double camera_height = box.min().z() + RigHeight(box.sizes().z(), calibration.baseline_m);
  // Every vertex gives the least rig distance D it fits at, in closed form. Seen facing
  // the rig (object x -> world -x), a vertex (x, y, z) lies x' = -x beyond the object's
  // base centre, at depth x' + D from a camera at lateral offset c = +-B/2, at
  // u = f (c + y) / (x' + D), v = f (z - h) / (x' + D) from the principal point (signs
  // aside). At the 2x step (D / 2): |u| <= base_fill W and |v| <= base_fill H; at scale
  // 1 any roll keeps it in view when hypot(u, v) <= roll_fill H / 2.
  const double half_u = params.base_fill * calibration.width;
  const double half_v = params.base_fill * calibration.height;
  const double radius = 0.5 * params.roll_fill * calibration.height;
  const double half_baseline = 0.5 * calibration.baseline_m;
  double distance = params.min_base_distance_m;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh.vertices[t[k]];
      const double depth = -p.x(), dz = std::abs(p.z() - camera_height);
      const double dy = std::abs(p.y()) + half_baseline;  // the farther camera
      const double scale2 =
          2.0 * (std::max(calibration.fx * dy / half_u, calibration.fy * dz / half_v) - depth);
      const double roll =
          std::max(calibration.fx, calibration.fy) * std::hypot(dy, dz) / radius - depth;
      distance = std::max({distance, scale2, roll});
    }
  }
  return std::min(distance, params.max_base_distance_m);
}

Result<StereoSample> MakeStereoSample(const StereoObject& object,
                                      const StereoConditions& conditions,
                                      const MeshCatalog& catalog, const StereoRenderer& renderer,
                                      uint64_t seed, const StereoSceneParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  SILHOUETTE_RETURN_IF_ERROR(renderer.params().Validate());
  SILHOUETTE_RETURN_IF_ERROR(CheckObject(object));
  if (!(conditions.scale > 0) || !(conditions.light_factor >= 0) ||
      !(conditions.occlusion_fraction >= 0 && conditions.occlusion_fraction < 1)) {
    return Status::InvalidArgument(
        "conditions: scale must be > 0, light_factor >= 0, occlusion_fraction in [0, 1)");
  }
  const MeshModel* model = catalog.Find(object.model_id);
  if (model == nullptr) {
    return Status::InvalidArgument("StereoObject " + object.name + ".model_id: \"" +
                                   object.model_id + "\" not in the catalogue");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const TriangleMesh> mesh, catalog.Mesh(*model));
  const StereoCalibration calibration = renderer.calibration();
  const Eigen::Vector3d size = mesh->Bounds().sizes();
  const double radius = 0.5 * std::hypot(size.x(), size.y());  // footprint, any heading
  const double base_distance = StereoBaseDistance(*mesh, calibration, params);
  const double distance = std::max(base_distance / conditions.scale,
                                   calibration.fx * calibration.baseline_m /
                                       (params.max_disparity_width_fraction * calibration.width));
  // Above the object's base (z = 0 of its frame).
  const double camera_height = model->elevation_m + RigHeight(size.z(), calibration.baseline_m);
  const double wall_x =
      radius + std::max(params.min_wall_gap_m, params.wall_gap_fraction * base_distance);
  const double baseline = calibration.baseline_m;

  StereoSample sample;
  sample.object_name = object.name;
  sample.class_name = model->class_name;
  sample.model_id = model->id;
  sample.conditions = conditions;
  sample.true_scale_m = MaxVertexDistance(*mesh);
  sample.base_distance_m = base_distance;
  sample.distance_m = distance;

  // The object's own rooms: the same seed gives each object different clutter.
  const uint64_t room_seed = SplitMix64(seed) ^ NameHash(object.name);

  // ---- Colours: a real room's (header) ----
  // Whether `c` is a shade of one of `colours` (the distractor rule of the header).
  auto shade_of = [&params](const Rgb& c, const std::vector<Rgb>& colours) {
    for (const Rgb& o : colours) {
      const internal::ShadedRegion shades =
          internal::MakeShadedRegion(o, params.shade_min, params.shade_max);
      const double distance =
          std::sqrt(static_cast<double>(internal::SegmentDistance2(c.z(), c.y(), c.x(), shades)));
      const double cosine = c.dot(o) / std::max(1e-9, c.norm() * o.norm());
      if (distance < params.min_background_colour_distance ||
          std::acos(std::clamp(cosine, -1.0, 1.0)) <
              params.min_background_colour_angle_deg * kPi / 180) {
        return true;
      }
    }
    return false;
  };
  // A surface's colour: a shade of one of the object's (object_shade_probability), or
  // any hue at up to `max_saturation`.
  auto room_colour = [&params, &object](std::mt19937_64& rng, double max_saturation) {
    // Each draw in a statement of its own: the order of a call's arguments (or of an
    // operator's operands) is the compiler's, and the room must not depend on it. This
    // order is the one g++ gave the evaluation's published rooms.
    if (std::bernoulli_distribution(params.object_shade_probability)(rng)) {
      const double gain = Uniform(rng, 0.6, 1.4);
      Rgb c = Pick(rng, object.colours) * gain;
      for (int k = 0; k < 3; ++k) {
        c[k] =
            std::clamp(c[k] + Uniform(rng, -params.shade_jitter, params.shade_jitter), 0.0, 255.0);
      }
      return c;
    }
    const double value = Uniform(rng, params.min_value, params.max_value);
    const double saturation = Uniform(rng, 0, max_saturation);
    const double hue = Uniform(rng, 0, 360);
    cv::Mat3f hsv(1, 1,
                  cv::Vec3f(static_cast<float>(hue), static_cast<float>(saturation),
                            static_cast<float>(value)));
    cv::Mat3f rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
    const cv::Vec3f v = rgb(0, 0);
    return Rgb(255.0 * v[0], 255.0 * v[1], 255.0 * v[2]);
  };
  std::mt19937_64 colour_rng = Stream(room_seed, kColourStream);
  auto textured = [&](Rgb colour) {
    FlatPaint flat;
    flat.colours = {colour};
    flat.texture_amplitude =
        Uniform(colour_rng, params.min_texture_amplitude, params.max_texture_amplitude);
    flat.texture_cell_m = params.texture_cell_m;
    return flat;
  };
  const FlatPaint wall_paint = textured(room_colour(colour_rng, params.wall_max_saturation));
  const FlatPaint floor_paint = textured(room_colour(colour_rng, params.wall_max_saturation));

  // ---- The object, the wall, the floor ----
  SceneParts parts;
  const Eigen::Isometry3d world_from_object =
      UprightPose(Eigen::Vector3d(0, 0, model->elevation_m), kPi + conditions.yaw.radians());
  FlatPaint object_paint;
  object_paint.colours = object.colours;
  object_paint.split_height_m = object.split_height_fraction * size.z();
  if (!params.omit_object) parts.Add(mesh, world_from_object, model->class_name, object_paint);
  // Big enough for the farthest rig (scale 0.5) at any roll: the image's half diagonal
  // is 0.76 of the distance at 640x480, fx 525.
  const double half_diagonal =
      std::hypot(calibration.width, calibration.height) / (2.0 * calibration.fx);
  const double far = std::max(2.0 * base_distance, distance) + wall_x;
  const double reach = camera_height + half_diagonal * far + 1.0;
  parts.AddBox(Eigen::Vector3d(wall_x, -reach, -1.0), Eigen::Vector3d(wall_x + 0.05, reach, reach),
               wall_paint, "wall");
  parts.AddBox(Eigen::Vector3d(-far - 1.0, -reach, -0.05), Eigen::Vector3d(wall_x, reach, 0.0),
               floor_paint, "floor");

  // ---- Rectangles on the wall, within its part seen at scale 1 ----
  std::mt19937_64 rect_rng = Stream(room_seed, kRectangleStream);
  const double wall_distance = base_distance + wall_x;
  const double half_y = wall_distance * 0.5 * calibration.width / calibration.fx;
  const double half_z = wall_distance * 0.5 * calibration.height / calibration.fy;
  const int rectangles =
      std::uniform_int_distribution<int>(0, params.max_wall_rectangles)(rect_rng);
  for (int i = 0; i < rectangles; ++i) {
    const double w = Uniform(rect_rng, 0.1, 0.35) * 2.0 * half_z;
    const double h = Uniform(rect_rng, 0.1, 0.35) * 2.0 * half_z;
    const double y = Uniform(rect_rng, -half_y, half_y);
    const double z =
        std::max(0.5 * h, Uniform(rect_rng, camera_height - half_z, camera_height + half_z));
    // Each a little before the last: no two coincide in depth.
    const double front = wall_x - 0.002 * (i + 1);
    parts.AddBox(Eigen::Vector3d(front, y - 0.5 * w, z - 0.5 * h),
                 Eigen::Vector3d(front + 0.001, y + 0.5 * w, z + 0.5 * h),
                 FlatPaintOf(room_colour(rect_rng, 1.0)), "wall_rectangle");
  }

  // ---- Distractors: beside (clear of the view of the object from either camera) or
  // wholly behind it, inside the wall, apart from each other ----
  std::vector<const MeshModel*> candidates;
  const double extent = FrontalExtent(*model);
  for (const MeshModel& m : catalog.models()) {
    const double ratio = FrontalExtent(m) / extent;
    if (m.class_name != model->class_name && m.elevation_m == 0.0 &&
        ratio >= params.distractor_min_size_ratio && ratio <= params.distractor_max_size_ratio) {
      candidates.push_back(&m);
    }
  }
  std::mt19937_64 distractor_rng = Stream(room_seed, kDistractorStream);
  const int distractors = std::uniform_int_distribution<int>(
      params.min_distractors, params.max_distractors)(distractor_rng);
  std::vector<std::pair<Eigen::Vector2d, double>> placed;  // centre, footprint radius
  const double margin = 0.02 + 0.05 * radius;
  for (int i = 0; i < distractors && !candidates.empty(); ++i) {
    const MeshModel* m = Pick(distractor_rng, candidates);
    SILHOUETTE_ASSIGN_OR_RETURN(std::shared_ptr<const TriangleMesh> dmesh, catalog.Mesh(*m));
    const Eigen::Vector3d dsize = dmesh->Bounds().sizes();
    const double r = 0.5 * std::hypot(dsize.x(), dsize.y());
    const double heading = Uniform(distractor_rng, -kPi, kPi);
    // Not in the colours of the evaluation object of its own class: a distractor chair
    // in the chair's blue would be a second evaluation object in the room, which the
    // recogniser may rightly name.
    Rgb colour = room_colour(distractor_rng, 1.0);
    for (int draw = 0; draw < 20; ++draw) {
      bool look_alike = false;
      for (StereoSplit split : {StereoSplit::kDevelopment, StereoSplit::kTest}) {
        for (const StereoObject& o : StereoObjects(split)) {
          const MeshModel* om = catalog.Find(o.model_id);
          if (om != nullptr && om->class_name == m->class_name && shade_of(colour, o.colours)) {
            look_alike = true;
          }
        }
      }
      if (!look_alike) break;
      colour = room_colour(distractor_rng, 1.0);
    }
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double x_lo = -radius + r, x_hi = wall_x - r - 0.01;
      if (x_hi < x_lo) break;
      const double x = Uniform(distractor_rng, x_lo, x_hi);
      const double half_view = (x + base_distance) * 0.5 * calibration.width / calibration.fx + r;
      const double y = Uniform(distractor_rng, -half_view, half_view);
      const bool behind = x - r >= radius + margin;
      const bool beside = std::abs(y) - r >= radius + 0.5 * baseline + margin;
      if (!behind && !beside) continue;
      bool apart = true;
      for (const auto& [c, rc] : placed) {
        if ((c - Eigen::Vector2d(x, y)).norm() < r + rc + margin) apart = false;
      }
      if (!apart) continue;
      placed.emplace_back(Eigen::Vector2d(x, y), r);
      FlatPaint flat;
      flat.colours = {colour};
      parts.Add(dmesh, UprightPose(Eigen::Vector3d(x, y, 0.0), heading), m->class_name, flat);
      break;
    }
  }

  // ---- The rig: level, looking along +x, rolled about its axis ----
  Eigen::Matrix3d world_from_optical;  // x right = -y, y down = -z, z forward = +x
  world_from_optical.col(0) = -Eigen::Vector3d::UnitY();
  world_from_optical.col(1) = -Eigen::Vector3d::UnitZ();
  world_from_optical.col(2) = Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d rig_rotation =
      world_from_optical *
      Eigen::AngleAxisd(conditions.roll.radians(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d rig_centre(-distance, 0.0, camera_height);
  StereoScene& scene = sample.scene;
  scene.world_from_left_camera = Eigen::Isometry3d::Identity();
  scene.world_from_left_camera.linear() = rig_rotation;
  scene.world_from_left_camera.translation() =
      rig_centre + rig_rotation * Eigen::Vector3d(-0.5 * baseline, 0.0, 0.0);
  scene.light = params.light;
  scene.light.factor = params.light.factor * conditions.light_factor;
  scene.target_object = params.omit_object ? -1 : 0;

  // ---- The occluder: a board before the object, slid in until `fraction` is hidden ----
  int unoccluded_pixels = 0;
  if (conditions.occlusion_fraction > 0 && !params.omit_object) {
    scene.paint = parts.paint;
    const auto build_start = std::chrono::steady_clock::now();
    SILHOUETTE_ASSIGN_OR_RETURN(scene.geometry,
                                EmbreeGeometry::Build(parts.instances, params.embree));
    sample.build_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
    SILHOUETTE_ASSIGN_OR_RETURN(const cv::Mat instances, renderer.RenderLeftInstances(scene));
    std::vector<Eigen::Vector3d> dirs;
    for (int v = 0; v < instances.rows; ++v) {
      for (int u = 0; u < instances.cols; ++u) {
        if (instances.at<int32_t>(v, u) == 1) {
          dirs.push_back(scene.world_from_left_camera.linear() * renderer.PixelRay(u, v));
        }
      }
    }
    if (dirs.empty()) {
      return Status::FailedPrecondition(object.name + ": not seen, occlusion cannot be measured");
    }
    unoccluded_pixels = static_cast<int>(dirs.size());
    std::mt19937_64 occluder_rng = Stream(room_seed, kOccluderStream);
    const int side = std::bernoulli_distribution(0.5)(occluder_rng) ? 1 : -1;
    const Rgb colour = room_colour(occluder_rng, 1.0);
    const double near_face = -0.5 * size.x();  // yaw 0 in the occlusion condition
    const Eigen::Vector3d origin = scene.world_from_left_camera.translation();
    const double x0 = origin.x() + params.occluder_depth_fraction * (near_face - origin.x());
    const double x1 = std::min(x0 + 0.02, 0.5 * (x0 + near_face));
    // The board's frame: x forward, n across into the board, t along its edge.
    const double lean = params.occluder_lean.radians();
    const Eigen::Vector3d n(0.0, side * std::cos(lean), std::sin(lean));
    const Eigen::Vector3d t = Eigen::Vector3d::UnitX().cross(n);
    const OccluderPlacement place =
        PlaceOccluder(dirs, origin, x0, x1, n, conditions.occlusion_fraction);
    // A plank: past the object's far rays by half the object's width, long enough along
    // its edge to cross the whole view.
    const double width = place.max_reach - place.offset + 0.5 * size.y() + 0.02;
    Eigen::Isometry3d board = Eigen::Isometry3d::Identity();
    board.linear().col(0) = Eigen::Vector3d::UnitX();
    board.linear().col(1) = n;
    board.linear().col(2) = t;
    board.translation() = Eigen::Vector3d(0.5 * (x0 + x1), 0, 0) + (place.offset + 0.5 * width) * n;
    FlatPaint flat;
    flat.colours = {colour};
    parts.Add(std::make_shared<const TriangleMesh>(
                  MakeBoxMesh(Eigen::Vector3d(0.5 * (x1 - x0), 0.5 * width, 2.0 * reach))),
              board, "occluder", flat);
  }

  scene.paint = parts.paint;
  const auto build_start = std::chrono::steady_clock::now();
  SILHOUETTE_ASSIGN_OR_RETURN(scene.geometry,
                              EmbreeGeometry::Build(parts.instances, params.embree));
  sample.build_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
  const uint64_t noise_seed =
      SplitMix64(Stream(room_seed, kNoiseStream)() ^
                 SplitMix64(static_cast<uint64_t>(conditions.condition) * 16 + conditions.step));
  SILHOUETTE_ASSIGN_OR_RETURN(sample.frame, renderer.Render(scene, noise_seed));
  sample.target_pixels = cv::countNonZero(sample.frame.left_mask);
  sample.target_clipped =
      TouchesBorder(sample.frame.left_mask) || TouchesBorder(sample.frame.right_mask);
  if (unoccluded_pixels > 0) {
    sample.occlusion_fraction = 1.0 - static_cast<double>(sample.target_pixels) / unoccluded_pixels;
  }
  return sample;
}

}  // namespace silhouette::sim
