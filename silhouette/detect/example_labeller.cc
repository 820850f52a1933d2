#include "silhouette/detect/example_labeller.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include "silhouette/range_image/range_image_renderer.h"

namespace silhouette {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Pixels of one candidate with a scan point, and of those the ones per marked instance.
struct MarkedCount {
  int64_t with_point = 0;
  std::map<int, int64_t> on_instance;
  int64_t on_marked() const {
    int64_t n = 0;
    for (const auto& [instance, count] : on_instance) n += count;
    return n;
  }
};

// Only the contour's bounding box is visited.
MarkedCount CountMarked(const Contour& contour, const RangeImage& image,
                        const std::vector<uint8_t>& marked) {
  const cv::Mat1b mask = ContourMask(contour, image.point_index.size());
  const cv::Rect box = contour.bbox & cv::Rect(0, 0, mask.cols, mask.rows);
  MarkedCount count;
  for (int r = box.y; r < box.y + box.height; ++r) {
    const uint8_t* m = mask[r];
    const int* idx = image.point_index[r];
    for (int c = box.x; c < box.x + box.width; ++c) {
      if (!m[c] || idx[c] < 0) continue;
      ++count.with_point;
      if (marked[idx[c]] != 0) ++count.on_instance[marked[idx[c]]];
    }
  }
  return count;
}

// Pixels of the whole image that show each marked instance: the objects as rendered.
std::map<int, int64_t> InstancePixels(const RangeImage& image, const std::vector<uint8_t>& marked) {
  std::map<int, int64_t> n;
  for (int r = 0; r < image.point_index.rows; ++r) {
    const int* idx = image.point_index[r];
    for (int c = 0; c < image.point_index.cols; ++c) {
      if (idx[c] >= 0 && marked[idx[c]] != 0) ++n[marked[idx[c]]];
    }
  }
  return n;
}

// The centroid of instance k's valid points (scanner frame).
Eigen::Vector3d MarkedCentroid(const Scan& scan, const std::vector<uint8_t>& marked, int k) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < scan.size(); ++i) {
    if (marked[i] != k || !scan.IsValid(i)) continue;
    sum += scan.points[i].cast<double>();
    ++n;
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : sum;
}

// Up in the scanner frame: the pose's, or the scanner's own z axis without one (a
// small tilt only turns the virtual cameras about a slightly leaning axis).
Eigen::Vector3d ScannerUp(const Scan& scan) {
  const Eigen::Quaterniond& q = scan.pose.orientation;
  if (HasNoPose(scan) || !q.coeffs().allFinite() || q.norm() < 1e-6)
    return Eigen::Vector3d::UnitZ();
  return q.normalized().inverse() * Eigen::Vector3d::UnitZ();
}

}  // namespace

std::vector<Eigen::Isometry3d> ObjectViewsAround(const Eigen::Vector3d& centre,
                                                 const Eigen::Vector3d& up,
                                                 const ExampleLabeller::ObjectViews& views) {
  // A camera at position p with orientation R (scanner frame) sees x at R^T (x - p).
  const auto view_from = [](const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
    Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
    camera.linear() = r;
    camera.translation() = p;
    return Eigen::Isometry3d(camera.inverse());
  };
  std::vector<Eigen::Isometry3d> out;
  if (!centre.allFinite() || centre.norm() < 1e-6) return out;
  const Eigen::Vector3d axis = up.normalized();
  for (const double yaw : views.yaw_deg) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw * std::numbers::pi / 180.0, axis).matrix();
    out.push_back(view_from(r, centre - r * centre));
  }
  for (const double f : views.distance_factors) {
    out.push_back(view_from(Eigen::Matrix3d::Identity(), centre - f * centre));
  }
  for (const double h : views.heights_m) {
    out.push_back(view_from(Eigen::Matrix3d::Identity(), h * axis));
  }
  return out;
}

Status ExampleLabeller::Params::Validate() const {
  Status s = segment.Validate();
  if (!s.ok()) return Status(s.code(), "segment." + s.message());
  s = candidates.Validate();
  if (!s.ok()) return Status(s.code(), "candidates." + s.message());
  if (views.empty()) return Status::InvalidArgument("views: at least one view is needed");
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].matrix().allFinite()) {
      return Status::InvalidArgument("views[" + std::to_string(i) + "]: not finite");
    }
  }
  if (!(positive_min_fraction > 0 && positive_min_fraction <= 1)) {
    return Status::InvalidArgument("positive_min_fraction: must be in (0, 1], got " +
                                   Num(positive_min_fraction));
  }
  if (!(negative_max_fraction >= 0 && negative_max_fraction < positive_min_fraction)) {
    return Status::InvalidArgument(
        "negative_max_fraction: must be in [0, positive_min_fraction = " +
        Num(positive_min_fraction) + "), got " + Num(negative_max_fraction));
  }
  for (const double yaw : object_views.yaw_deg) {
    if (!(std::fabs(yaw) <= 90)) {
      return Status::InvalidArgument("object_views.yaw_deg: each must be in [-90, 90], got " +
                                     Num(yaw));
    }
  }
  for (const double f : object_views.distance_factors) {
    if (!(f > 0 && f <= 10)) {
      return Status::InvalidArgument(
          "object_views.distance_factors: each must be in (0, 10], got " + Num(f));
    }
  }
  for (const double h : object_views.heights_m) {
    if (!(std::isfinite(h) && std::fabs(h) <= 10)) {
      return Status::InvalidArgument("object_views.heights_m: each must be in [-10, 10], got " +
                                     Num(h));
    }
  }
  if (!(positive_min_coverage >= 0 && positive_min_coverage <= 1)) {
    return Status::InvalidArgument("positive_min_coverage: must be in [0, 1], got " +
                                   Num(positive_min_coverage));
  }
  return Status::Ok();
}

Status ExampleLabeller::LabelView(const Scan& scan, const LabelGrid& labels,
                                  const std::vector<uint8_t>& marked, const Eigen::Isometry3d& view,
                                  int view_index, int only_instance,
                                  std::map<int, InstanceCoverage>* instances,
                                  std::vector<LabelledContour>* out) const {
  const std::string where = "view " + std::to_string(view_index);
  Result<ViewSegmentation> seg = segmenter_.SegmentView(scan, labels, view);
  if (!seg.ok()) return seg.status().WithPrefix(where);
  Result<ViewCandidates> candidates = candidates_.Generate(scan, *seg);
  if (!candidates.ok()) return candidates.status().WithPrefix(where);
  const std::map<int, int64_t> object_pixels = InstancePixels(seg->image, marked);
  std::vector<LabelledContour> labelled;
  std::set<int> whole_in_one_contour;  // instances a single contour holds as a positive
  for (Candidate& candidate : candidates->candidates) {
    const MarkedCount count = CountMarked(candidate.contour, seg->image, marked);
    if (count.with_point == 0) continue;
    const bool single = candidate.parts.size() == 1;
    // The instance the candidate shows most of.
    int instance = 0;
    int64_t on_instance = 0;
    for (const auto& [k, n] : count.on_instance) {
      if (n > on_instance) instance = k, on_instance = n;
    }
    const double with_point = static_cast<double>(count.with_point);
    const double fraction = static_cast<double>(count.on_marked()) / with_point;
    bool positive = false;
    if (instance != 0) {
      // "Stored as positive example in case of correct segmentation" (sec. 5): the
      // candidate must be mostly that object AND hold most of it; a fragment (one
      // leg) is neither a positive nor a negative.
      const double purity = static_cast<double>(on_instance) / with_point;
      const auto rendered = object_pixels.find(instance);
      const double held =
          rendered == object_pixels.end()
              ? 0.0
              : static_cast<double>(on_instance) / static_cast<double>(rendered->second);
      positive = purity >= params_.positive_min_fraction && held >= params_.positive_min_coverage;
      if (positive && single) whole_in_one_contour.insert(instance);
      if (instances != nullptr) {
        InstanceCoverage& best = (*instances)[instance];
        if (held > best.coverage) best.coverage = held, best.purity = purity;
      }
    }
    if (only_instance != 0 && !(positive && instance == only_instance)) continue;
    if (!positive && fraction > params_.negative_max_fraction) continue;  // ambiguous
    if (!positive && !single && !params_.union_negatives) continue;
    LabelledContour lc;
    lc.view_index = view_index;
    lc.positive = positive;
    lc.marked_fraction = fraction;
    lc.instance = positive ? instance : 0;
    lc.parts = static_cast<int>(candidate.parts.size());
    lc.contour = std::move(candidate.contour);
    labelled.push_back(std::move(lc));
  }
  for (LabelledContour& lc : labelled) {
    // A union is the object's positive only where no single contour holds it: the
    // object's own outline is the better example wherever the cascade kept it whole.
    if (lc.positive && lc.parts > 1 && whole_in_one_contour.count(lc.instance) != 0) continue;
    if (lc.positive && instances != nullptr) ++(*instances)[lc.instance].positives;
    out->push_back(std::move(lc));
  }
  return Status::Ok();
}

ExampleLabeller::ExampleLabeller(const Params& params)
    : params_(params), segmenter_(params.segment), candidates_(params.candidates) {}

Result<std::vector<LabelledContour>> ExampleLabeller::Label(
    const Scan& scan, const std::vector<uint8_t>& marked,
    std::vector<InstanceCoverage>* coverage) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (scan.width <= 0 || scan.height <= 0 ||
      marked.size() != static_cast<size_t>(scan.width) * static_cast<size_t>(scan.height)) {
    return Status::InvalidArgument("marked: expected one flag per scan cell (" +
                                   std::to_string(std::max(0, scan.width)) + " x " +
                                   std::to_string(std::max(0, scan.height)) + "), got " +
                                   std::to_string(marked.size()));
  }
  std::map<int, InstanceCoverage> instances;
  for (uint8_t m : marked) {
    if (m != 0) instances[m].instance = m;
  }
  if (instances.empty()) {
    return Status::InvalidArgument("marked: no point is marked as the object");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const LabelGrid labels, segmenter_.Label(scan));
  std::vector<LabelledContour> out;
  for (size_t v = 0; v < params_.views.size(); ++v) {
    SILHOUETTE_RETURN_IF_ERROR(LabelView(scan, labels, marked, params_.views[v],
                                         static_cast<int>(v), 0, &instances, &out));
  }
  // Views around each instance (ObjectViews): its positives only, after the training
  // views' so that those keep their indices. Off (the default): no pass for centroids.
  const ObjectViews& around = params_.object_views;
  int view_index = static_cast<int>(params_.views.size());
  if (!around.yaw_deg.empty() || !around.distance_factors.empty() || !around.heights_m.empty()) {
    for (const auto& [instance, unused] : instances) {
      const Eigen::Vector3d centre = MarkedCentroid(scan, marked, instance);
      for (const Eigen::Isometry3d& view : ObjectViewsAround(centre, ScannerUp(scan), around)) {
        SILHOUETTE_RETURN_IF_ERROR(
            LabelView(scan, labels, marked, view, view_index++, instance, nullptr, &out));
      }
    }
  }
  if (coverage != nullptr) {
    coverage->clear();
    for (const auto& [k, c] : instances) coverage->push_back(c);
  }
  return out;
}

std::vector<uint8_t> MarkPointsInBox(const Scan& scan, const Eigen::Vector3d& min_m,
                                     const Eigen::Vector3d& max_m) {
  const size_t n = std::min(scan.points.size(), scan.valid.size());
  std::vector<uint8_t> marked(
      std::max(0, scan.width) * static_cast<size_t>(std::max(0, scan.height)), 0);
  const Eigen::Vector3f lo = min_m.cast<float>(), hi = max_m.cast<float>();
  for (size_t i = 0; i < n && i < marked.size(); ++i) {
    if (!scan.valid[i]) continue;
    const Eigen::Vector3f& p = scan.points[i];
    // NaN fails every comparison, so a broken point is never marked.
    marked[i] = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  return marked;
}

Result<std::vector<uint8_t>> MarkPointIndices(const Scan& scan,
                                              const std::vector<int64_t>& indices) {
  const int64_t n = static_cast<int64_t>(std::max(0, scan.width)) * std::max(0, scan.height);
  std::vector<uint8_t> marked(static_cast<size_t>(n), 0);
  for (size_t k = 0; k < indices.size(); ++k) {
    const int64_t i = indices[k];
    if (i < 0 || i >= n) {
      return Status::InvalidArgument("indices[" + std::to_string(k) + "]: point index " +
                                     std::to_string(i) + " out of range [0, " + std::to_string(n) +
                                     ")");
    }
    marked[static_cast<size_t>(i)] = 1;
  }
  return marked;
}

Result<std::vector<uint8_t>> MarkPointsUnderMask(const Scan& scan, const cv::Mat1b& mask,
                                                 const Segmenter& segmenter) {
  SILHOUETTE_ASSIGN_OR_RETURN(const LabelGrid labels, segmenter.Label(scan));
  const RangeImageRenderer renderer(segmenter.params().render);
  SILHOUETTE_ASSIGN_OR_RETURN(const RangeImage image, renderer.Render(scan, labels));
  if (mask.size() != image.point_index.size()) {
    return Status::InvalidArgument("mask: expected " + std::to_string(image.point_index.cols) +
                                   " x " + std::to_string(image.point_index.rows) +
                                   " (the scanner view's range image), got " +
                                   std::to_string(mask.cols) + " x " + std::to_string(mask.rows));
  }
  std::vector<uint8_t> marked(static_cast<size_t>(scan.size()), 0);
  // The point each mask pixel shows...
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* m = mask[r];
    const int* idx = image.point_index[r];
    for (int c = 0; c < mask.cols; ++c) {
      if (m[c] && idx[c] >= 0) marked[idx[c]] = 1;
    }
  }
  // ... and every drawn point projecting into the mask on the visible surface: the image
  // has about one pixel per point, so some points are nobody's nearest vertex.
  const RangeImageRenderer::Params& rp = segmenter.params().render;
  for (int i = 0; i < scan.size(); ++i) {
    if (marked[i] || !scan.valid[i]) continue;
    if (rp.Removes(labels[i])) continue;
    const Eigen::Vector3d p = scan.points[i].cast<double>();
    const Eigen::Vector2d px = image.projection.Project(p);
    const int c = static_cast<int>(std::floor(px.x())), r = static_cast<int>(std::floor(px.y()));
    if (c < 0 || r < 0 || c >= mask.cols || r >= mask.rows || !mask(r, c)) continue;
    const float surface = image.range_m(r, c);
    if (surface > 0 && p.norm() <= surface + rp.max_jump_m) marked[i] = 1;
  }
  return marked;
}

}  // namespace silhouette
