#include "silhouette/floor/wall_labeller.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/floor/point_moments.h"

namespace silhouette {
namespace {

// One tile's plane, when it is flat and vertical (a wall candidate).
struct TilePlane {
  bool candidate = false;
  PointMoments moments;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  int region = -1;
};

// A region's plane n.p + d = 0 and its extent.
struct Region {
  PointMoments moments;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double d = 0;
  bool wall = false;
};

Status Positive(double v, const char* field) {
  if (v > 0 && std::isfinite(v)) return Status::Ok();
  return Status::InvalidArgument(std::string("WallLabeller.Params.") + field +
                                 ": must be finite and > 0, got " + std::to_string(v));
}

Status NonNegative(double v, const char* field) {
  if (v >= 0 && std::isfinite(v)) return Status::Ok();
  return Status::InvalidArgument(std::string("WallLabeller.Params.") + field +
                                 ": must be finite and >= 0, got " + std::to_string(v));
}

Status Angle90(Angle a, const char* field) {
  if (a.radians() > 0 && a.degrees() < 90) return Status::Ok();
  return Status::InvalidArgument(std::string("WallLabeller.Params.") + field +
                                 ": must lie in (0, 90) deg, got " + std::to_string(a.degrees()) +
                                 " deg");
}

}  // namespace

Status WallLabeller::Params::Validate() const {
  if (tile_rows < 2 || tile_cols < 2) {
    return Status::InvalidArgument("WallLabeller.Params.tile_rows/tile_cols: must be >= 2, got " +
                                   std::to_string(tile_rows) + " x " + std::to_string(tile_cols));
  }
  if (min_tile_points < 3 || min_tile_points > tile_rows * tile_cols) {
    return Status::InvalidArgument(
        "WallLabeller.Params.min_tile_points: must lie in [3, tile_rows x tile_cols], got " +
        std::to_string(min_tile_points));
  }
  SILHOUETTE_RETURN_IF_ERROR(Positive(max_rms_m, "max_rms_m"));
  SILHOUETTE_RETURN_IF_ERROR(NonNegative(rms_per_m, "rms_per_m"));
  SILHOUETTE_RETURN_IF_ERROR(Positive(max_rms_ratio, "max_rms_ratio"));
  SILHOUETTE_RETURN_IF_ERROR(Angle90(max_tilt, "max_tilt"));
  SILHOUETTE_RETURN_IF_ERROR(Angle90(max_normal_change, "max_normal_change"));
  SILHOUETTE_RETURN_IF_ERROR(Positive(max_offset_m, "max_offset_m"));
  SILHOUETTE_RETURN_IF_ERROR(Positive(min_width_m, "min_width_m"));
  SILHOUETTE_RETURN_IF_ERROR(Positive(min_height_m, "min_height_m"));
  SILHOUETTE_RETURN_IF_ERROR(NonNegative(band_m, "band_m"));
  SILHOUETTE_RETURN_IF_ERROR(NonNegative(band_per_m, "band_per_m"));
  return Status::Ok();
}

Result<int> WallLabeller::Label(const Scan& scan, const Eigen::Vector3f& up_f,
                                LabelGrid& labels) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (labels.size() != static_cast<size_t>(scan.size()) || scan.valid.size() != labels.size() ||
      scan.points.size() != labels.size()) {
    return Status::InvalidArgument("labels: expected one per scan cell (" +
                                   std::to_string(scan.size()) + "), got " +
                                   std::to_string(labels.size()));
  }
  if (!up_f.allFinite() || !(up_f.norm() > 1e-6f)) {
    return Status::InvalidArgument("up: must be a finite, non-zero direction");
  }
  if (!params_.enabled || scan.size() == 0) return 0;
  const Params& p = params_;
  const Eigen::Vector3d up = up_f.cast<double>().normalized();
  const int tiles_r = (scan.height + p.tile_rows - 1) / p.tile_rows;
  const int tiles_c = (scan.width + p.tile_cols - 1) / p.tile_cols;
  std::vector<TilePlane> tiles(static_cast<size_t>(tiles_r) * tiles_c);
  const auto is_object = [&](int i) {
    return labels[i] == PointLabel::kObject && scan.valid[i] != 0 && scan.points[i].allFinite();
  };

  // The tiles' fits.
  for (int r = 0; r < scan.height; ++r) {
    TilePlane* row_tiles = &tiles[static_cast<size_t>(r / p.tile_rows) * tiles_c];
    for (int c = 0; c < scan.width; ++c) {
      const int i = scan.Index(r, c);
      if (is_object(i)) row_tiles[c / p.tile_cols].moments.Add(scan.points[i].cast<double>());
    }
  }
  const double max_vertical = std::sin(p.max_tilt.radians());
  for (TilePlane& t : tiles) {
    if (t.moments.count < p.min_tile_points) continue;
    const std::optional<PointMoments::Fit> fit = t.moments.PlaneFit();
    if (!fit) continue;
    const double rms = std::sqrt(fit->variances[0]);
    const double range = fit->centroid.norm();
    t.centroid = fit->centroid;
    t.normal = fit->normal;
    t.scatter = fit->axes * fit->variances.asDiagonal() * fit->axes.transpose();
    t.candidate = std::abs(fit->normal.dot(up)) <= max_vertical &&
                  rms <= p.max_rms_m + p.rms_per_m * range &&
                  rms <= p.max_rms_ratio * std::sqrt(fit->variances[1]);
  }

  // Regions: candidate tiles joined with their 4-neighbours on the same plane.
  const double min_cos = std::cos(p.max_normal_change.radians());
  const auto same_plane = [&](const TilePlane& a, const TilePlane& b) {
    return std::abs(a.normal.dot(b.normal)) >= min_cos &&
           std::abs(a.normal.dot(b.centroid - a.centroid)) <= p.max_offset_m &&
           std::abs(b.normal.dot(a.centroid - b.centroid)) <= p.max_offset_m;
  };
  std::vector<Region> regions;
  std::vector<int> stack;
  for (int seed = 0; seed < static_cast<int>(tiles.size()); ++seed) {
    if (!tiles[seed].candidate || tiles[seed].region >= 0) continue;
    const int id = static_cast<int>(regions.size());
    Region& region = regions.emplace_back();
    std::vector<int> members;
    tiles[seed].region = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      members.push_back(t);
      region.moments.Add(tiles[t].moments);
      const int tr = t / tiles_c, tc = t % tiles_c;
      const int neighbours[4][2] = {{tr - 1, tc}, {tr + 1, tc}, {tr, tc - 1}, {tr, tc + 1}};
      for (const auto& [nr, nc] : neighbours) {
        if (nr < 0 || nc < 0 || nr >= tiles_r || nc >= tiles_c) continue;
        const int n = nr * tiles_c + nc;
        if (!tiles[n].candidate || tiles[n].region >= 0) continue;
        if (!same_plane(tiles[t], tiles[n])) continue;
        tiles[n].region = id;
        stack.push_back(n);
      }
    }
    const std::optional<PointMoments::Fit> fit = region.moments.PlaneFit();
    if (!fit) continue;
    region.normal = fit->normal;
    region.d = -fit->normal.dot(fit->centroid);
    // The extent along the floor and up: the tiles' centroids, each widened by its own
    // half size along the axis (sqrt(3) sigma of a uniform spread).
    const Eigen::Vector3d along = up.cross(region.normal).normalized();
    const Eigen::Vector3d vertical = region.normal.cross(along);
    double lo_a = HUGE_VAL, hi_a = -HUGE_VAL, lo_v = HUGE_VAL, hi_v = -HUGE_VAL;
    for (const int t : members) {
      const Eigen::Matrix3d& scatter = tiles[t].scatter;
      const double half_a = std::sqrt(3.0 * along.dot(scatter * along));
      const double half_v = std::sqrt(3.0 * vertical.dot(scatter * vertical));
      const double a = along.dot(tiles[t].centroid), v = vertical.dot(tiles[t].centroid);
      lo_a = std::min(lo_a, a - half_a), hi_a = std::max(hi_a, a + half_a);
      lo_v = std::min(lo_v, v - half_v), hi_v = std::max(hi_v, v + half_v);
    }
    region.wall = hi_a - lo_a >= p.min_width_m && hi_v - lo_v >= p.min_height_m;
  }

  // The points: those of wall tiles and of the tiles beside them, within the band.
  int marked = 0;
  for (int tr = 0; tr < tiles_r; ++tr) {
    for (int tc = 0; tc < tiles_c; ++tc) {
      int walls[9];
      int num_walls = 0;
      for (int nr = std::max(0, tr - 1); nr <= std::min(tiles_r - 1, tr + 1); ++nr) {
        for (int nc = std::max(0, tc - 1); nc <= std::min(tiles_c - 1, tc + 1); ++nc) {
          const int id = tiles[nr * tiles_c + nc].region;
          if (id < 0 || !regions[id].wall) continue;
          if (std::find(walls, walls + num_walls, id) == walls + num_walls) walls[num_walls++] = id;
        }
      }
      if (num_walls == 0) continue;
      const int r_end = std::min(scan.height, (tr + 1) * p.tile_rows);
      const int c_end = std::min(scan.width, (tc + 1) * p.tile_cols);
      for (int r = tr * p.tile_rows; r < r_end; ++r) {
        for (int c = tc * p.tile_cols; c < c_end; ++c) {
          const int i = scan.Index(r, c);
          if (!is_object(i)) continue;
          const Eigen::Vector3d q = scan.points[i].cast<double>();
          const double band = p.band_m + p.band_per_m * q.norm();
          for (int k = 0; k < num_walls; ++k) {
            const Region& w = regions[walls[k]];
            if (std::abs(w.normal.dot(q) + w.d) <= band) {
              labels[i] = PointLabel::kWall;
              ++marked;
              break;
            }
          }
        }
      }
    }
  }
  return marked;
}

}  // namespace silhouette
