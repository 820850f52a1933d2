#include "tools/eval/stereo_middlebury.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "silhouette/stereo/colour/colour_clusterer.h"
#include "silhouette/stereo/curves/curve_feature_detector.h"
#include "silhouette/stereo/match/stereo_matcher.h"
#include "silhouette/stereo/recognise/stereo_measurer.h"
#include "silhouette/stereo/scale/object_scale.h"
#include "tools/eval/stereo_truth.h"

namespace silhouette::eval {
namespace {

struct Scene {
  const char* name;
  const char* left;
  const char* right;
  const char* truth;
  double truth_scale;  // stored value = disparity * truth_scale (PROVENANCE.md)
};

// The scenes of shared/data/stereo_middlebury_2001_2003 (its PROVENANCE.md).
constexpr Scene kScenes[] = {
    {"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16},
    {"venus", "im2.png", "im6.png", "disp2.pgm", 8},
    {"teddy", "im2.png", "im6.png", "disp2.png", 4},
    {"cones", "im2.png", "im6.png", "disp2.png", 4},
};

// Surfaces of the ground truth: 4-connected regions whose neighbours' disparities
// differ by at most `join` (0 = unknown, never joined), that do not touch the border.
std::vector<cv::Mat> ObjectsOf(const cv::Mat1f& disparity, double join, int min_pixels,
                               int max_objects) {
  cv::Mat1i label(disparity.size(), 0);
  std::vector<std::pair<int, cv::Mat>> found;
  int next = 0;
  std::vector<cv::Point> stack;
  for (int y = 0; y < disparity.rows; ++y) {
    for (int x = 0; x < disparity.cols; ++x) {
      if (label(y, x) != 0 || disparity(y, x) <= 0) continue;
      ++next;
      cv::Mat mask = cv::Mat::zeros(disparity.size(), CV_8UC1);
      int count = 0;
      bool border = false;
      stack.assign(1, cv::Point(x, y));
      label(y, x) = next;
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        mask.at<uint8_t>(p) = 255;
        ++count;
        border = border || p.x == 0 || p.y == 0 || p.x == disparity.cols - 1 ||
                 p.y == disparity.rows - 1;
        const cv::Point around[] = {{p.x + 1, p.y}, {p.x - 1, p.y}, {p.x, p.y + 1}, {p.x, p.y - 1}};
        for (const cv::Point& q : around) {
          if (q.x < 0 || q.y < 0 || q.x >= disparity.cols || q.y >= disparity.rows) continue;
          if (label(q) != 0 || disparity(q) <= 0) continue;
          if (std::abs(disparity(q) - disparity(p)) > join) continue;
          label(q) = next;
          stack.push_back(q);
        }
      }
      if (!border && count >= min_pixels) found.emplace_back(count, mask);
    }
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<cv::Mat> out;
  for (size_t i = 0; i < found.size() && static_cast<int>(i) < max_objects; ++i) {
    out.push_back(found[i].second);
  }
  return out;
}

// The left mask moved to the right view by the ground-truth disparity (x - d), holes of
// the forward warp closed.
cv::Mat WarpToRight(const cv::Mat& left_mask, const cv::Mat1f& disparity) {
  cv::Mat right = cv::Mat::zeros(left_mask.size(), CV_8UC1);
  for (int y = 0; y < left_mask.rows; ++y) {
    for (int x = 0; x < left_mask.cols; ++x) {
      if (left_mask.at<uint8_t>(y, x) == 0) continue;
      const int xr = cvRound(x - disparity(y, x));
      if (xr >= 0 && xr < right.cols) right.at<uint8_t>(y, xr) = 255;
    }
  }
  cv::morphologyEx(right, right, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8UC1));
  return right;
}

// The largest outer contour of a mask, every pixel.
std::vector<cv::Point> OuterBoundary(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Point> best;
  for (auto& c : contours) {
    if (c.size() > best.size()) best = std::move(c);
  }
  return best;
}

}  // namespace

Status MiddleburyOptions::Validate() const {
  if (!(fx >= 0) || !std::isfinite(fx)) return Status::InvalidArgument("fx: must be >= 0");
  if (!(baseline_m > 0) || !std::isfinite(baseline_m)) {
    return Status::InvalidArgument("baseline_m: must be positive");
  }
  if (!(join_disparity_px > 0)) return Status::InvalidArgument("join_disparity_px: must be > 0");
  if (!(min_object_fraction > 0 && min_object_fraction < 1)) {
    return Status::InvalidArgument("min_object_fraction: must be in (0, 1)");
  }
  if (max_objects_per_scene < 1) return Status::InvalidArgument("max_objects_per_scene: < 1");
  return Status::Ok();
}

Result<std::vector<MiddleburyObject>> RunMiddleburyScale(const MiddleburyOptions& options) {
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  const std::filesystem::path root =
      std::filesystem::path(options.data_dir) / "stereo_middlebury_2001_2003";
  if (!std::filesystem::is_directory(root)) {
    return Status::NotFound(root.string() + ": not a folder");
  }
  const ColourClusterer clusterer((ColourClusterer::Params()));
  const StereoMeasurer measurer((StereoMeasurer::Params()));
  std::vector<MiddleburyObject> out;
  for (const Scene& scene : kScenes) {
    const std::filesystem::path dir = root / scene.name;
    StereoPair pair;
    pair.left = cv::imread((dir / scene.left).string(), cv::IMREAD_COLOR);
    pair.right = cv::imread((dir / scene.right).string(), cv::IMREAD_COLOR);
    const cv::Mat raw = cv::imread((dir / scene.truth).string(), cv::IMREAD_GRAYSCALE);
    if (pair.left.empty() || pair.right.empty() || raw.empty()) {
      return Status::NotFound((dir).string() + ": images missing or unreadable");
    }
    cv::Mat1f disparity;
    raw.convertTo(disparity, CV_32F, 1.0 / scene.truth_scale);
    StereoCalibration& c = pair.calibration;
    c.fx = c.fy = options.fx > 0 ? options.fx : pair.left.cols;
    c.cx = (pair.left.cols - 1) / 2.0;
    c.cy = (pair.left.rows - 1) / 2.0;
    c.baseline_m = options.baseline_m;
    c.width = pair.left.cols;
    c.height = pair.left.rows;
    const int min_pixels = static_cast<int>(options.min_object_fraction * pair.left.total() + 0.5);
    const std::vector<cv::Mat> masks =
        ObjectsOf(disparity, options.join_disparity_px, min_pixels, options.max_objects_per_scene);
    for (size_t k = 0; k < masks.size(); ++k) {
      MiddleburyObject o;
      o.scene = scene.name;
      o.index = static_cast<int>(k);
      o.pixels = cv::countNonZero(masks[k]);
      o.mean_disparity = cv::mean(disparity, masks[k])[0];
      // The truth's full extent: the ground-truth outline, triangulated.
      std::vector<std::vector<cv::Point>> outlines;
      cv::findContours(masks[k].clone(), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      std::vector<Eigen::Vector3d> outline_points;
      for (const auto& outline : outlines) {
        for (const cv::Point& p : outline) {
          const double d = TruthDisparityNear(disparity, p);
          if (d > 0) outline_points.push_back(TriangulateDisparity(c, p.x, p.y, d));
        }
      }
      o.extent_m = FarthestPair(outline_points).distance;
      {
        // Ground-truth masks in both views: features, matching and D alone.
        const StereoMeasurer::Params p;
        Result<std::vector<CurveFeature>> lf =
            CurveFeatureDetector(p.curves).Detect(OuterBoundary(masks[k]));
        Result<std::vector<CurveFeature>> rf =
            CurveFeatureDetector(p.curves).Detect(OuterBoundary(WarpToRight(masks[k], disparity)));
        Result<std::vector<StereoMatch>> matches =
            lf.ok() && rf.ok()
                ? StereoMatcher(p.matcher).Match(*lf, *rf, c)
                : Result<std::vector<StereoMatch>>(lf.ok() ? rf.status() : lf.status());
        Result<ObjectScaleMeasurement> scale =
            matches.ok() ? ObjectScale(p.scale).Measure(*matches)
                         : Result<ObjectScaleMeasurement>(matches.status());
        if (scale.ok()) {
          o.mask_measured = true;
          o.mask_matches = static_cast<int>(matches->size());
          o.mask_scale_m = scale->scale_m;
          o.mask_truth_scale_m = TruthScaleOfMatches(*matches, *lf, disparity, c);
          o.mask_error_percent =
              o.mask_truth_scale_m > 0
                  ? 100 * std::abs(o.mask_scale_m - o.mask_truth_scale_m) / o.mask_truth_scale_m
                  : 0;
        } else {
          o.mask_why_not = scale.status().ToString();
        }
      }
      Result<ColourClustering> colours = clusterer.Cluster(pair.left, masks[k]);
      Result<StereoMeasurement> m =
          colours.ok()
              ? measurer.Measure(pair, colours->descriptor)
              : Result<StereoMeasurement>(colours.status().WithPrefix("colour clustering"));
      if (!m.ok()) {
        o.why_not = m.status().ToString();
        out.push_back(std::move(o));
        continue;
      }
      o.silhouette_measured = true;
      o.silhouette_scale_m = m->silhouette.scale_m;
      o.truth_silhouette_scale_m = TruthSilhouetteScale(m->left.mask, masks[k], disparity, c);
      o.silhouette_error_percent =
          o.truth_silhouette_scale_m > 0
              ? 100 * std::abs(o.silhouette_scale_m - o.truth_silhouette_scale_m) /
                    o.truth_silhouette_scale_m
              : 0;
      if (!m->thesis_status.ok()) {
        o.why_not = m->thesis_status.ToString();
        out.push_back(std::move(o));
        continue;
      }
      o.measured = true;
      o.matches = static_cast<int>(m->matches.size());
      o.scale_m = m->scale.scale_m;
      o.truth_scale_m = TruthScaleOfMatches(m->matches, m->left_features, disparity, c);
      o.error_percent =
          o.truth_scale_m > 0 ? 100 * std::abs(o.scale_m - o.truth_scale_m) / o.truth_scale_m : 0;
      out.push_back(std::move(o));
    }
  }
  return out;
}

std::string FormatMiddleburyMarkdown(const std::vector<MiddleburyObject>& objects,
                                     const MiddleburyOptions& options) {
  std::ostringstream md;
  char buf[512];
  md << "### 3D scale on Middlebury pairs with ground-truth disparity\n\n";
  md << "Nominal rig: fx = " << (options.fx > 0 ? std::to_string(options.fx) : "image width")
     << " px, baseline " << options.baseline_m
     << " m (the scenes ship none; the relative error does not depend on it).\n\n";
  md << "| scene | object | pixels | mean disparity | GT masks: matches | D | D truth | error "
        "| colour segmentation: matches | D | D truth | error | silhouette scale | its truth | "
        "error | GT outline extent |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto cells = [&](bool measured, int matches, double d, double truth, double error) {
    if (!measured) return std::string("| failed | - | - | - ");
    std::snprintf(buf, sizeof(buf), "| %d | %.3f m | %.3f m | %.1f %% ", matches, d, truth, error);
    return std::string(buf);
  };
  std::vector<std::string> notes;
  for (const MiddleburyObject& o : objects) {
    std::snprintf(buf, sizeof(buf), "| %s | %d | %d | %.1f px ", o.scene.c_str(), o.index, o.pixels,
                  o.mean_disparity);
    md << buf
       << cells(o.mask_measured, o.mask_matches, o.mask_scale_m, o.mask_truth_scale_m,
                o.mask_error_percent)
       << cells(o.measured, o.matches, o.scale_m, o.truth_scale_m, o.error_percent);
    if (o.silhouette_measured) {
      std::snprintf(buf, sizeof(buf), "| %.3f m | %.3f m | %.1f %% ", o.silhouette_scale_m,
                    o.truth_silhouette_scale_m, o.silhouette_error_percent);
      md << buf;
    } else {
      md << "| failed | - | - ";
    }
    std::snprintf(buf, sizeof(buf), "| %.3f m |\n", o.extent_m);
    md << buf;
    const std::string id = o.scene + " " + std::to_string(o.index);
    if (!o.mask_measured) notes.push_back(id + ", GT masks: " + o.mask_why_not);
    if (!o.measured) notes.push_back(id + ", colour segmentation: " + o.why_not);
  }
  if (!notes.empty()) {
    md << "\nFailures:\n\n";
    for (const std::string& n : notes) md << "- " << n << "\n";
  }
  return md.str();
}

}  // namespace silhouette::eval
