#include "tools/sim/scene_command.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tools/sim/command_support.h"
#include "tools/sim/mesh_scenes.h"
#include "tools/sim/scan_labels.h"

namespace silhouette::sim {
namespace {

struct Options {
  uint64_t seed = 1;
  std::string out;
  std::string labels;
  int points_per_line = 361;
  int lines = 500;
  double noise = 0.01;
  double max_range = 80.0;
  double dropout = 0.0;
  double noise_per_m = 0.0;
  double mixed_pixels = 0.0;
  double max_tilt_deg = 3.0;
  bool follow_floor = false;
  double ceiling_probability = 1.0;
  double height = 0.5;
  double pitch_deg = 0.0;
  std::string floor = "flat";
  int objects = 5;
  std::string classes;
  std::string require;
  std::string models;
  double heading_spread_deg = 180.0;
  std::string data;
  std::string sensor = "3dls";
  bool outdoor = false;
  double outdoor_size = 40.0;
};

// The subcommand, to ask which options were given (the lidar's own defaults otherwise).
CLI::App*& Command() {
  static CLI::App* command = nullptr;
  return command;
}

Options& Opts() {
  static Options options;
  return options;
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

CLI::App* AddSceneCommand(CLI::App& app) {
  Options& o = Opts();
  o.data = DefaultSharedDataDir();
  CLI::App* cmd = app.add_subcommand(
      "scene", "Scan a seeded room furnished with real CAD meshes (Sweet Home 3D, robot)");
  cmd->add_option("--seed", o.seed, "Random seed (fixes the room, objects and noise)")
      ->capture_default_str();
  cmd->add_option("--out", o.out, "Output .pcd or .3d file (.3d also writes .pose)")->required();
  cmd->add_option("--labels", o.labels,
                  "Also write per-cell labels here: one line per cell, \"kind instance class\"");
  cmd->add_option("--points-per-line", o.points_per_line, "181, 361 or 721")->capture_default_str();
  cmd->add_option("--lines", o.lines, "250 or 500")->capture_default_str();
  cmd->add_option("--noise", o.noise, "Range noise sigma in metres")->capture_default_str();
  cmd->add_option("--max-range", o.max_range, "Returns beyond this (m) are lost")
      ->capture_default_str();
  cmd->add_option("--dropout", o.dropout, "Probability that a return is lost")
      ->capture_default_str();
  cmd->add_option("--noise-per-m", o.noise_per_m, "Noise sigma grows by this per metre of range")
      ->capture_default_str();
  cmd->add_option("--mixed-pixels", o.mixed_pixels,
                  "Largest share by which a return at a depth edge moves toward the other "
                  "surface (0 = clean edges)")
      ->capture_default_str();
  cmd->add_option("--max-tilt", o.max_tilt_deg, "Largest floor tilt (deg) for tilted/uneven")
      ->capture_default_str();
  cmd->add_flag("--follow-floor", o.follow_floor,
                "The scanner leans with the floor (a robot standing on it)");
  cmd->add_option("--ceiling-probability", o.ceiling_probability,
                  "Share of rooms that get a ceiling")
      ->capture_default_str();
  cmd->add_option("--height", o.height, "Scanner height above the floor (m)")
      ->capture_default_str();
  cmd->add_option("--pitch", o.pitch_deg, "Scanner pitch in degrees (positive looks down)")
      ->capture_default_str();
  cmd->add_option("--floor", o.floor, "flat, tilted or uneven")
      ->check(CLI::IsMember({"flat", "tilted", "uneven"}))
      ->capture_default_str();
  cmd->add_option("--objects", o.objects, "Number of objects")->capture_default_str();
  cmd->add_option("--classes", o.classes,
                  "Comma-separated classes to draw from (default: person, chair, table, desk, "
                  "bookshelf, door, lamp, robot)");
  cmd->add_option("--require", o.require, "Comma-separated classes placed once each first");
  cmd->add_option("--models", o.models,
                  "Comma-separated model ids (catalog obj_path) allowed; default all");
  cmd->add_option("--heading-spread", o.heading_spread_deg,
                  "Headings within +-this of facing the scanner (deg); 180 = any")
      ->capture_default_str();
  cmd->add_option("--sensor", o.sensor,
                  "3dls (the paper's scanner: --points-per-line, --lines) or lidar64 (a 64-beam "
                  "spinning lidar, HDL-64E: 64 x 2048 over 360 deg, 2 cm noise, 120 m range, "
                  "1.73 m high unless --height, the room centred on it, objects 2-15 m away all "
                  "around; a .pcd gets a ring field) or depthcam (a Kinect-class depth camera: "
                  "640 x 480, f 525 px, 4.5 m range, depth noise 2 mm + 0.5 % of range, 2 % "
                  "dropouts, mixed pixels; 1 m high unless --height, objects 1.5-4.3 m away "
                  "within 24 deg of the optical axis)")
      ->check(CLI::IsMember({"3dls", "lidar64", "depthcam"}))
      ->capture_default_str();
  cmd->add_flag("--outdoor", o.outdoor,
                "An open outdoor space: no walls, no ceiling, --outdoor-size a side");
  cmd->add_option("--outdoor-size", o.outdoor_size, "Side of the outdoor space (m)")
      ->capture_default_str();
  cmd->add_option("--data", o.data,
                  "Shared data folder with meshes_sweethome3d/ and meshes_robot/ "
                  "(default: $SILHOUETTE_SHARED_DATA or the build's)")
      ->capture_default_str();
  Command() = cmd;
  return cmd;
}

int RunSceneCommand() {
  const Options& o = Opts();
  MeshSceneParams params;
  params.num_objects = o.objects;
  if (!o.classes.empty()) params.classes = SplitCommas(o.classes);
  params.required_classes = SplitCommas(o.require);
  params.model_ids = SplitCommas(o.models);
  params.floor = o.floor == "tilted"   ? FloorShape::kTilted
                 : o.floor == "uneven" ? FloorShape::kUneven
                                       : FloorShape::kFlat;
  params.scanner_height_m = o.height;
  params.scanner_pitch = Degrees(o.pitch_deg);
  params.heading_spread = Degrees(o.heading_spread_deg);
  params.max_floor_tilt = Degrees(o.max_tilt_deg);
  params.scanner_follows_floor = o.follow_floor;
  params.ceiling_probability = o.ceiling_probability;

  if (o.outdoor) {
    params.walls = false;
    params.ceiling = false;
    params.room_min_size_m = params.room_max_size_m = Eigen::Vector2d::Constant(o.outdoor_size);
  }

  const bool lidar = o.sensor == "lidar64";
  const auto given = [](const char* flag) { return Command() && Command()->count(flag) > 0; };
  SyntheticScanner::Params scanner_params;
  scanner_params.points_per_line = o.points_per_line;
  scanner_params.lines = o.lines;
  scanner_params.range_noise_sigma_m = o.noise;
  scanner_params.max_range_m = o.max_range;
  if (lidar) {
    // The sensor's own resolution, noise and range unless given; the eval's mount
    // (range_protocol.h LidarConditions: KITTI's 1.73 m, persons 2-15 m).
    const SyntheticScanner::Params hdl = SyntheticScanner::Params::Hdl64e();
    scanner_params.geometry = hdl.geometry;
    scanner_params.row_elevations = hdl.row_elevations;
    scanner_params.lines = hdl.lines;
    scanner_params.points_per_line =
        given("--points-per-line") ? o.points_per_line : hdl.points_per_line;
    scanner_params.horizontal_fov = hdl.horizontal_fov;
    if (!given("--noise")) scanner_params.range_noise_sigma_m = hdl.range_noise_sigma_m;
    if (!given("--max-range")) scanner_params.max_range_m = hdl.max_range_m;
    if (!given("--height")) params.scanner_height_m = 1.73;
    params.scanner_at_room_centre = true;
    params.max_azimuth = Degrees(180);
    params.min_range_m = 2.0;
    params.max_range_m = 15.0;
  }
  const bool camera = o.sensor == "depthcam";
  if (camera) {
    // The camera's own model unless given; the eval's mount and ranges
    // (range_protocol.h DepthCameraConditions).
    scanner_params = SyntheticScanner::Params::DepthCamera();
    if (given("--noise")) scanner_params.range_noise_sigma_m = o.noise;
    if (given("--max-range")) scanner_params.max_range_m = o.max_range;
    if (!given("--height")) params.scanner_height_m = 1.0;
    params.min_range_m = 1.5;
    params.max_range_m = 4.3;
    params.max_azimuth = Degrees(24);
  }
  if (!camera || given("--dropout")) scanner_params.dropout_probability = o.dropout;
  if (!camera || given("--noise-per-m")) scanner_params.range_noise_per_m = o.noise_per_m;
  if (!camera || given("--mixed-pixels")) scanner_params.mixed_pixel_max_share = o.mixed_pixels;
  if (Status st = scanner_params.Validate(); !st.ok()) return FailWith(st);

  Result<MeshCatalog> catalog = MeshCatalog::LoadSharedData(o.data);
  if (!catalog.ok()) return FailWith(catalog.status());
  Result<MeshSceneSample> sample = MakeMeshScene(params, *catalog, o.seed);
  if (!sample.ok()) return FailWith(sample.status());

  const SyntheticScanner scanner(scanner_params);
  const auto start = std::chrono::steady_clock::now();
  // The noise stream is derived from the seed, apart from the scene's streams.
  Result<SyntheticScan> scan =
      scanner.Capture(sample->scene, sample->scanner_pose, o.seed ^ 0x5CA9A11D5EEDull);
  const double scan_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!scan.ok()) return FailWith(scan.status());

  Status written = EndsWith(o.out, ".3d") ? Write3dtk(scan->scan, o.out)
                   : lidar                ? WritePcdRings(scan->scan, o.out)
                                          : WritePcdBinary(scan->scan, o.out);
  if (!written.ok()) return FailWith(written);
  if (!o.labels.empty()) {
    // A sweep file holds its valid points in firing order: its labels follow them.
    const bool ring_file = lidar && !EndsWith(o.out, ".3d");
    Status st = ring_file ? WriteLabels(*scan, RingFileCells(scan->scan), o.labels)
                          : WriteLabels(*scan, o.labels);
    if (!st.ok()) return FailWith(st);
  }

  std::map<int32_t, int> points;
  for (int i = 0; i < scan->scan.size(); ++i) {
    if (scan->scan.IsValid(i) && scan->kind[i] == SurfaceKind::kObject) ++points[scan->instance[i]];
  }
  std::printf(
      "wrote %s%s%s: %dx%d, %d valid points; Embree build %.1f ms (%zu triangles), "
      "scan %.1f ms\n",
      o.out.c_str(), o.labels.empty() ? "" : " and ", o.labels.c_str(), scan->scan.width,
      scan->scan.height, scan->scan.CountValid(), 1e3 * sample->build_seconds,
      sample->geometry->num_triangles(), 1e3 * scan_seconds);
  std::printf("instance\tclass\tpoints\trange_m\tmodel\n");
  const Eigen::Vector3d origin = sample->scanner_pose.position;
  for (const PlacedObject& obj : sample->objects) {
    const Eigen::Vector3d c = obj.world_from_object.translation();
    std::printf("%d\t%s\t%d\t%.2f\t%s\n", obj.instance_id, obj.class_name.c_str(),
                points[obj.instance_id], (c - origin).head<2>().norm(), obj.model_id.c_str());
  }
  return 0;
}

}  // namespace silhouette::sim
