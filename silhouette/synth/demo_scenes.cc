#include "silhouette/synth/demo_scenes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Independent streams per (seed, index, purpose).
uint64_t MixSeed(uint64_t seed, uint64_t index, uint64_t purpose) {
  return SplitMix64(seed ^ SplitMix64(index ^ SplitMix64(purpose)));
}

Eigen::Quaterniond Yaw(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

// Lowest floor height under a rectangle of `size` (x, y) centred on xy, turned by yaw,
// so that an object based there touches the floor everywhere on a tilted floor.
double LowestFloorUnder(const SceneFloor& floor, const Eigen::Vector2d& xy,
                        const Eigen::Vector2d& size, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  double lowest = floor.HeightAt(xy.x(), xy.y());
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      const double lx = 0.5 * sx * size.x(), ly = 0.5 * sy * size.y();
      lowest = std::min(lowest, floor.HeightAt(xy.x() + c * lx - s * ly, xy.y() + s * lx + c * ly));
    }
  }
  return lowest;
}

int Append(SyntheticScene& scene, SceneObject object) {
  scene.objects.push_back(std::move(object));
  return static_cast<int>(scene.objects.size());
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

}  // namespace

int AddPerson(SyntheticScene& scene, const Eigen::Vector2d& xy, Angle heading, double height_m,
              const std::string& class_name) {
  const double s = height_m / 1.75;
  const double h = heading.radians();
  const Eigen::Vector2d fwd(std::cos(h), std::sin(h));
  const Eigen::Vector2d left(-std::sin(h), std::cos(h));
  const double base = scene.floor.HeightAt(xy.x(), xy.y());
  // Body point `f` forward, `l` left of xy, `z` above the floor at xy.
  auto at = [&](double f, double l, double z) {
    const Eigen::Vector2d p = xy + s * (f * fwd + l * left);
    return Eigen::Vector3d(p.x(), p.y(), base + s * z);
  };
  SceneObject person{class_name, {}};
  for (double side : {-1.0, 1.0}) {
    // Shoes, flat on the floor under each foot; feet 0.36 m apart ("legs apart").
    const Eigen::Vector2d foot = xy + s * (0.04 * fwd + side * 0.18 * left);
    const Eigen::Vector3d shoe_size = s * Eigen::Vector3d(0.26, 0.10, 0.08);
    const double shoe_base = LowestFloorUnder(scene.floor, foot, shoe_size.head<2>(), h);
    person.parts.push_back(
        OrientedBox{Eigen::Vector3d(foot.x(), foot.y(), shoe_base + 0.5 * shoe_size.z()),
                    0.5 * shoe_size, Yaw(h)});
    // Leg from the ankle to the hip, spread outwards.
    const double ankle_z = (shoe_base - base) / s + 0.10;
    person.parts.push_back(
        Capsule{at(0.0, side * 0.17, ankle_z), at(0.0, side * 0.09, 0.90), s * 0.065});
    // Arm from the shoulder, held off the torso so the silhouette shows a gap.
    person.parts.push_back(
        Capsule{at(0.0, side * 0.22, 1.43), at(0.0, side * 0.33, 0.80), s * 0.045});
  }
  person.parts.push_back(
      OrientedBox{at(0.0, 0.0, 1.18), s * Eigen::Vector3d(0.11, 0.18, 0.31), Yaw(h)});
  person.parts.push_back(Capsule{at(0.0, 0.0, 1.47), at(0.0, 0.0, 1.56), s * 0.05});
  person.parts.push_back(Sphere{at(0.0, 0.0, 1.64), s * 0.11});
  return Append(scene, std::move(person));
}

int AddBox(SyntheticScene& scene, const Eigen::Vector3d& size_m, const Eigen::Vector2d& xy,
           Angle yaw, const std::string& class_name) {
  const double base = LowestFloorUnder(scene.floor, xy, size_m.head<2>(), yaw.radians());
  SceneObject box{class_name, {}};
  box.parts.push_back(OrientedBox{Eigen::Vector3d(xy.x(), xy.y(), base + 0.5 * size_m.z()),
                                  0.5 * size_m, Yaw(yaw.radians())});
  return Append(scene, std::move(box));
}

int AddCylinder(SyntheticScene& scene, double radius_m, double height_m, const Eigen::Vector2d& xy,
                const std::string& class_name) {
  const double d = 2.0 * radius_m;
  const double base = std::min(LowestFloorUnder(scene.floor, xy, {d, d}, 0.0),
                               LowestFloorUnder(scene.floor, xy, {d, d}, kPi / 4));
  SceneObject cylinder{class_name, {}};
  cylinder.parts.push_back(
      VerticalCylinder{Eigen::Vector3d(xy.x(), xy.y(), base), radius_m, height_m});
  return Append(scene, std::move(cylinder));
}

int AddChair(SyntheticScene& scene, const Eigen::Vector2d& xy, Angle yaw,
             const std::string& class_name) {
  const double h = yaw.radians();
  const Eigen::Vector2d fwd(std::cos(h), std::sin(h));
  const Eigen::Vector2d left(-std::sin(h), std::cos(h));
  const double base = LowestFloorUnder(scene.floor, xy, {0.45, 0.45}, h);
  auto at = [&](double f, double l, double z) {
    const Eigen::Vector2d p = xy + f * fwd + l * left;
    return Eigen::Vector3d(p.x(), p.y(), base + z);
  };
  SceneObject chair{class_name, {}};
  for (double f : {-0.2, 0.2}) {
    for (double l : {-0.2, 0.2}) {
      chair.parts.push_back(
          OrientedBox{at(f, l, 0.215), Eigen::Vector3d(0.02, 0.02, 0.215), Yaw(h)});
    }
  }
  chair.parts.push_back(
      OrientedBox{at(0.0, 0.0, 0.45), Eigen::Vector3d(0.225, 0.225, 0.02), Yaw(h)});
  chair.parts.push_back(
      OrientedBox{at(-0.205, 0.0, 0.68), Eigen::Vector3d(0.02, 0.225, 0.21), Yaw(h)});
  return Append(scene, std::move(chair));
}

DemoScene MakeDemoScene(int index, uint64_t seed) {
  std::mt19937_64 rng(MixSeed(seed, static_cast<uint64_t>(index), 1));
  DemoScene demo;
  SyntheticScene& scene = demo.scene;

  const double tilt = Uniform(rng, 0.0, 2.0) * kPi / 180.0;
  const double tilt_dir = Uniform(rng, 0.0, 2.0 * kPi);
  scene.floor.normal = Eigen::Vector3d(std::sin(tilt) * std::cos(tilt_dir),
                                       std::sin(tilt) * std::sin(tilt_dir), std::cos(tilt));
  const double wavelength = Uniform(rng, 1.5, 4.0);
  const double wave_dir = Uniform(rng, 0.0, 2.0 * kPi);
  const double k = 2.0 * kPi / wavelength;
  scene.floor.undulations.push_back(
      {Eigen::Vector2d(k * std::cos(wave_dir), k * std::sin(wave_dir)), Uniform(rng, 0.0, 0.004),
       Uniform(rng, 0.0, 2.0 * kPi)});

  // The room holds every placement below with at least 0.3 m to spare.
  const double room_top = Uniform(rng, 2.6, 3.2);
  SceneWalls walls;
  // One draw per statement: the order of a call's arguments is unspecified (gcc and
  // clang differ), and a seed must give the same room with every compiler. The draws
  // keep the order gcc gave them, so the scenes stay what every figure was measured on.
  const double center_y = Uniform(rng, -0.4, 0.4);
  const double center_x = Uniform(rng, 2.5, 3.5);
  walls.center = Eigen::Vector2d(center_x, center_y);
  const double size_y = Uniform(rng, 9.0, 10.0);
  const double size_x = Uniform(rng, 10.0, 11.0);
  walls.size_m = Eigen::Vector2d(size_x, size_y);
  walls.top_m = room_top;
  scene.walls = walls;
  scene.ceiling = SceneCeiling{room_top, Eigen::Vector3d::UnitZ()};

  demo.scanner_pose = ScannerPoseOnFloor(scene.floor, Eigen::Vector2d::Zero(), 0.5, Angle());

  const double person_range = Uniform(rng, 2.0, 6.0);
  const double person_azimuth = Uniform(rng, -35.0, 35.0) * kPi / 180.0;
  const Eigen::Vector2d person_xy =
      person_range * Eigen::Vector2d(std::cos(person_azimuth), std::sin(person_azimuth));
  const double person_height = Uniform(rng, 1.6, 1.9);
  const double person_heading = Uniform(rng, 0.0, 2.0 * kPi);
  demo.person_instance = AddPerson(scene, person_xy, Radians(person_heading), person_height);

  const int distractors = std::uniform_int_distribution<int>(1, 3)(rng);
  std::vector<Eigen::Vector2d> taken = {person_xy};
  const Eigen::Vector2d room_half = 0.5 * walls.size_m;
  for (int d = 0; d < distractors; ++d) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double range = Uniform(rng, 1.5, 7.0);
      const double azimuth = Uniform(rng, -60.0, 60.0) * kPi / 180.0;
      const Eigen::Vector2d xy = range * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth));
      const bool is_box = Uniform(rng, 0.0, 1.0) < 0.5;
      const double radius = is_box ? 0.5 : Uniform(rng, 0.1, 0.3);
      if (((xy - walls.center).cwiseAbs() - room_half).maxCoeff() > -(radius + 0.3)) continue;
      bool clear = true;
      for (const Eigen::Vector2d& other : taken) clear = clear && (xy - other).norm() > 1.2;
      // In front of the person and within its angular width plus ours: it would hide it.
      const double half_width = std::atan2(0.5 + radius, range);
      if (range < person_range && std::abs(azimuth - person_azimuth) < half_width) clear = false;
      if (!clear) continue;
      if (is_box) {
        const double size_z = Uniform(rng, 0.3, 0.7);
        const double size_y = Uniform(rng, 0.3, 0.7);
        const double size_x = Uniform(rng, 0.3, 0.7);
        const Eigen::Vector3d size(size_x, size_y, size_z);
        AddBox(scene, size, xy, Radians(Uniform(rng, 0.0, kPi)));
      } else {
        AddCylinder(scene, radius, Uniform(rng, 0.4, 1.2), xy);
      }
      taken.push_back(xy);
      break;
    }
  }
  return demo;
}

Result<std::vector<DemoTrainingScan>> MakeDemoTrainingScans(
    int count, uint64_t seed, const SyntheticScanner::Params& params) {
  if (count < 0) {
    return Status::InvalidArgument("MakeDemoTrainingScans: count must be >= 0, got " +
                                   std::to_string(count));
  }
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  const SyntheticScanner scanner(params);
  std::vector<DemoTrainingScan> out;
  out.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    const DemoScene demo = MakeDemoScene(i, seed);
    SILHOUETTE_ASSIGN_OR_RETURN(
        SyntheticScan synthetic,
        scanner.Capture(demo.scene, demo.scanner_pose, MixSeed(seed, static_cast<uint64_t>(i), 2)));
    DemoTrainingScan scan;
    scan.marked.resize(synthetic.instance.size());
    for (size_t j = 0; j < synthetic.instance.size(); ++j) {
      scan.marked[j] = synthetic.scan.valid[j] && synthetic.instance[j] == demo.person_instance;
    }
    scan.scan = std::move(synthetic.scan);
    out.push_back(std::move(scan));
  }
  return out;
}

}  // namespace silhouette
