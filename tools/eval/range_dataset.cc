#include "tools/eval/range_dataset.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "tools/sim/mesh_scenes.h"
#include "tools/sim/random_streams.h"

namespace silhouette::eval {
namespace {

constexpr const char* kPerson = "person";

// Non-person classes that stand on the floor (the mesh scenes' default minus person).
const std::vector<std::string>& ClutterClasses() {
  static const std::vector<std::string> classes = {"chair", "table", "desk", "bookshelf",
                                                   "door",  "lamp",  "robot"};
  return classes;
}

// Scenes drawn per wild scan before giving up on keeping the person half visible.
constexpr int kMaxSceneDraws = 20;
// Mixed into a scan's seed for the lidar's outdoor-or-room draw ("OUTDOOR").
constexpr uint64_t kOutdoorTag = 0x4F5554444F4F52ull;

// Share of the person's cells that other objects hide: the person alone (on the floor,
// exact ranges) against the scan, over the cells whose return the scan kept.
Result<double> OccludedFraction(const sim::MeshSceneSample& sample, const sim::PlacedObject& person,
                                const SyntheticScanner::Params& scanner_params,
                                const SyntheticScan& scan) {
  SyntheticScene alone;
  alone.floor = sample.scene.floor;
  SILHOUETTE_ASSIGN_OR_RETURN(
      alone, sim::WithMeshes(alone, {{person.mesh, person.WorldFromMesh(), person.class_name}}));
  SyntheticScanner::Params exact = scanner_params;
  exact.range_noise_sigma_m = 0;
  exact.range_noise_per_m = 0;
  exact.dropout_probability = 0;
  exact.mixed_pixel_max_share = 0;
  SILHOUETTE_ASSIGN_OR_RETURN(const SyntheticScan only,
                              SyntheticScanner(exact).Capture(alone, sample.scanner_pose, 0));
  int64_t seen = 0, hidden = 0;
  for (size_t i = 0; i < only.instance.size() && i < scan.instance.size(); ++i) {
    if (only.kind[i] != SurfaceKind::kObject || !scan.scan.valid[i]) continue;
    ++seen;
    hidden += scan.instance[i] != person.instance_id;
  }
  return seen == 0 ? 0.0 : static_cast<double>(hidden) / static_cast<double>(seen);
}

}  // namespace

Status RangeSceneOptions::Validate() const {
  if (sensor == Sensor::kLidar64) {
    if (!(lidar.min_range_m > 0 && lidar.max_range_m > lidar.min_range_m)) {
      return Status::InvalidArgument("lidar.max_range_m: must exceed lidar.min_range_m > 0");
    }
    if (!(lidar.outdoor_share >= 0 && lidar.outdoor_share <= 1)) {
      return Status::InvalidArgument("lidar.outdoor_share: must be in [0, 1]");
    }
    if (lidar.outdoor_objects < 1 || lidar.outdoor_objects > 30) {
      return Status::InvalidArgument("lidar.outdoor_objects: must be in [1, 30]");
    }
    if (!(lidar.min_contour_area_px >= 0 && std::isfinite(lidar.min_contour_area_px))) {
      return Status::InvalidArgument("lidar.min_contour_area_px: must be finite and >= 0");
    }
  } else if (sensor == Sensor::kDepthCamera) {
    if (!(depth_camera.min_range_m > 0 && depth_camera.max_range_m > depth_camera.min_range_m)) {
      return Status::InvalidArgument(
          "depth_camera.max_range_m: must exceed depth_camera.min_range_m > 0");
    }
  } else if (points_per_line != 181 && points_per_line != 361 && points_per_line != 721) {
    return Status::InvalidArgument("points_per_line: must be 181, 361 or 721, got " +
                                   std::to_string(points_per_line));
  }
  if (sensor == Sensor::k3dls && lines != 250 && lines != 500) {
    return Status::InvalidArgument("lines: must be 250 or 500, got " + std::to_string(lines));
  }
  if (objects < 1 || objects > 20) {
    return Status::InvalidArgument("objects: must be in [1, 20], got " + std::to_string(objects));
  }
  if (!(heading_spread.degrees() >= 0 && heading_spread.degrees() <= 180)) {
    return Status::InvalidArgument("heading_spread: must be in [0, 180] deg, got " +
                                   std::to_string(heading_spread.degrees()));
  }
  if (!(min_range_m > 0 && max_range_m > min_range_m)) {
    return Status::InvalidArgument("max_range_m: must exceed min_range_m > 0");
  }
  if (!(wild.max_person_occlusion >= 0 && wild.max_person_occlusion <= 1)) {
    return Status::InvalidArgument("wild.max_person_occlusion: must be in [0, 1]");
  }
  return Status::Ok();
}

Result<RangeScan> MakeRangeScan(const sim::MeshCatalog& catalog, const RangeSceneOptions& options,
                                bool train, int index, uint64_t seed) {
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  const auto start = std::chrono::steady_clock::now();
  const MeshRole role = StreamRole(options.split, train);
  sim::MeshSceneParams params;
  params.num_objects = options.objects;
  params.classes = ClutterClasses();
  params.required_classes = {kPerson};
  // The stream's person, clutter and carried-object meshes.
  params.model_ids = PersonModels(role);
  std::vector<std::string> other_classes = ClutterClasses();
  for (const std::string& c : params.carried_classes) other_classes.push_back(c);
  for (const std::string& id : ClutterModels(catalog, other_classes, role)) {
    params.model_ids.push_back(id);
  }
  params.min_range_m = options.min_range_m;
  params.max_range_m = options.max_range_m;
  SyntheticScanner::Params scanner_params;
  scanner_params.points_per_line = options.points_per_line;
  scanner_params.lines = options.lines;
  // The lidar's scans: outdoors or in a room, drawn once per scan (not per redraw).
  const uint64_t stream_seed = StreamSeed(seed, options.split, train, index);
  const bool outdoor =
      options.sensor == Sensor::kLidar64 &&
      static_cast<double>(sim::SplitMix64(stream_seed ^ kOutdoorTag) >> 11) * 0x1.0p-53 <
          options.lidar.outdoor_share;
  ApplySensor(options.sensor, options.lidar, options.depth_camera, outdoor, &params,
              &scanner_params);
  ApplyProtocol(options.protocol, options.heading_spread, options.wild, &params, &scanner_params);
  const SyntheticScanner scanner(scanner_params);
  const bool wild = options.protocol == Protocol::kWild;

  for (int draw = 0; draw < kMaxSceneDraws; ++draw) {
    const uint64_t scan_seed = stream_seed ^ (draw == 0 ? 0 : sim::SplitMix64(draw));
    SILHOUETTE_ASSIGN_OR_RETURN(sim::MeshSceneSample sample,
                                sim::MakeMeshScene(params, catalog, scan_seed));
    RangeScan out;
    SILHOUETTE_ASSIGN_OR_RETURN(out.scan,
                                scanner.Capture(sample.scene, sample.scanner_pose, ~scan_seed));
    const sim::PlacedObject* person = nullptr;
    for (const sim::PlacedObject& object : sample.objects) {
      if (object.class_name == kPerson) person = &object;
    }
    if (person == nullptr) return Status::Internal("MakeRangeScan: the scene has no person");
    for (const sim::PlacedObject& object : sample.objects) {
      out.carrying = out.carrying || object.carried_by == person->instance_id;
    }
    if (wild) {
      SILHOUETTE_ASSIGN_OR_RETURN(out.occluded_fraction,
                                  OccludedFraction(sample, *person, scanner_params, out.scan));
      if (out.occluded_fraction > options.wild.max_person_occlusion) continue;
    }
    out.marked = MarkClass(out.scan, kPerson);
    out.person_model = person->model_id;
    out.person_height_m = person->size_m.z();
    out.in_contact = person->in_contact;
    out.has_ceiling = sample.scene.ceiling.has_value();
    out.floor_tilt_deg =
        Radians(std::acos(std::clamp(sample.scene.floor.normal.normalized().z(), -1.0, 1.0)))
            .degrees();
    out.true_pose = sample.scanner_pose;
    out.person_range_m =
        (person->world_from_object.translation() - sample.scanner_pose.position).head<2>().norm();
    out.outdoor = outdoor;
    // Under kWild the pose is not given: the pipeline sees the scanner frame only.
    if (wild) out.scan.scan.pose = Pose();
    out.capture_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  return Status::FailedPrecondition("MakeRangeScan: scan " + std::to_string(index) + ": " +
                                    std::to_string(kMaxSceneDraws) + " scenes all hid more than " +
                                    std::to_string(options.wild.max_person_occlusion) +
                                    " of the person");
}

std::vector<uint8_t> MarkClass(const SyntheticScan& scan, const std::string& class_name) {
  std::vector<uint8_t> marked(static_cast<size_t>(scan.scan.size()), 0);
  const size_t n = std::min({marked.size(), scan.kind.size(), scan.instance.size()});
  for (size_t i = 0; i < n; ++i) {
    if (scan.kind[i] != SurfaceKind::kObject || !scan.scan.valid[i]) continue;
    const int32_t id = scan.instance[i];
    marked[i] = id > 0 && static_cast<size_t>(id) < scan.instance_class.size() &&
                scan.instance_class[id] == class_name;
  }
  return marked;
}

ContourTruth MeasureContourTruth(const Contour& contour, const RangeImage& image,
                                 const std::vector<uint8_t>& marked) {
  const cv::Mat1b mask = ContourMask(contour, image.point_index.size());
  int64_t with_point = 0, inside_marked = 0, image_marked = 0;
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* m = mask[r];
    const int* idx = image.point_index[r];
    for (int c = 0; c < mask.cols; ++c) {
      const bool is_marked =
          idx[c] >= 0 && static_cast<size_t>(idx[c]) < marked.size() && marked[idx[c]] != 0;
      image_marked += is_marked;
      if (!m[c] || idx[c] < 0) continue;
      ++with_point;
      inside_marked += is_marked;
    }
  }
  ContourTruth truth;
  if (with_point > 0) truth.fraction = static_cast<double>(inside_marked) / with_point;
  if (image_marked > 0) truth.coverage = static_cast<double>(inside_marked) / image_marked;
  return truth;
}

void CutAway(Scan& scan, std::vector<uint8_t>& marked, double fraction, bool from_below) {
  if (!(fraction > 0)) return;
  const Eigen::Isometry3d world_from_scanner = scan.pose.ToIsometry();
  const size_t n = std::min(marked.size(), scan.points.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<double> z(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (!marked[i] || !scan.valid[i]) continue;
    z[i] = (world_from_scanner * scan.points[i].cast<double>()).z();
    lo = std::min(lo, z[i]);
    hi = std::max(hi, z[i]);
  }
  if (!(hi > lo)) return;
  const double cut = from_below ? lo + fraction * (hi - lo) : hi - fraction * (hi - lo);
  for (size_t i = 0; i < n; ++i) {
    if (!marked[i] || !scan.valid[i]) continue;
    if (from_below ? z[i] < cut : z[i] > cut) {
      marked[i] = 0;
      scan.valid[i] = 0;
      scan.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    }
  }
}

}  // namespace silhouette::eval
