#include "server/grpc/request_convert.h"

#include <string>

#include "silhouette/detect/example_labeller.h"

namespace silhouette {
namespace {

constexpr int kMaxInstances = 255;  // a marking value is one byte

// Instance k + 1 for the points of lists[k] (indices into the cloud as sent).
Result<std::vector<uint8_t>> MarkWireInstances(const Scan& scan, const ScanFromWire& wire,
                                               const std::vector<const v1::PointIndices*>& lists,
                                               const std::string& field) {
  if (lists.empty()) return Status::InvalidArgument(field + ": no instance given");
  if (static_cast<int>(lists.size()) > kMaxInstances) {
    return Status::InvalidArgument(field + ": " + std::to_string(lists.size()) +
                                   " instances, at most " + std::to_string(kMaxInstances));
  }
  std::vector<uint8_t> marked(static_cast<size_t>(scan.size()), 0);
  for (size_t k = 0; k < lists.size(); ++k) {
    const std::string where = lists.size() == 1 && field.ends_with(".indices")
                                  ? field
                                  : field + "[" + std::to_string(k) + "]";
    if (lists[k]->indices().empty()) return Status::InvalidArgument(where + ": no point index");
    for (int64_t index : lists[k]->indices()) {
      if (index < 0 || index >= wire.wire_points) {
        return Status::InvalidArgument(where + ": index " + std::to_string(index) +
                                       " outside the scan's " + std::to_string(wire.wire_points) +
                                       " points");
      }
      // A point without a return has no cell (organized by ring): nothing to mark.
      const int64_t at = wire.WireToScanIndex(index);
      if (at < 0) continue;
      uint8_t& cell = marked[static_cast<size_t>(at)];
      if (cell != 0 && cell != k + 1) {
        return Status::InvalidArgument(where + ": point " + std::to_string(index) +
                                       " is also in instance " + std::to_string(cell - 1));
      }
      cell = static_cast<uint8_t>(k + 1);
    }
  }
  return marked;
}

Result<std::vector<uint8_t>> MarkWireLabels(const Scan& scan, const ScanFromWire& wire,
                                            const v1::PointLabels& labels,
                                            const std::string& field) {
  if (labels.labels_size() != wire.wire_points) {
    return Status::InvalidArgument(field + ": " + std::to_string(labels.labels_size()) +
                                   " labels for a scan of " + std::to_string(wire.wire_points) +
                                   " points (one per point)");
  }
  std::vector<uint8_t> marked(static_cast<size_t>(scan.size()), 0);
  for (int i = 0; i < labels.labels_size(); ++i) {
    const uint32_t label = labels.labels(i);
    if (label > kMaxInstances) {
      return Status::InvalidArgument(field + "[" + std::to_string(i) + "]: instance " +
                                     std::to_string(label) + " above " +
                                     std::to_string(kMaxInstances));
    }
    const int64_t at = wire.WireToScanIndex(i);
    if (at >= 0) marked[static_cast<size_t>(at)] = static_cast<uint8_t>(label);
  }
  return marked;
}

}  // namespace

Result<std::vector<ServiceCore::Example>> ExamplesFromProto(const v1::AddExamplesRequest& request,
                                                            const ConvertLimits& limits,
                                                            const Segmenter& segmenter) {
  std::vector<ServiceCore::Example> examples;
  for (int i = 0; i < request.examples_size(); ++i) {
    const std::string field = "examples[" + std::to_string(i) + "]";
    const v1::TrainingExample& in = request.examples(i);
    ServiceCore::Example ex;
    if (in.has_silhouette()) {
      ex.is_silhouette = true;
      Result<cv::Mat1b> image =
          GrayImageFromProto(in.silhouette().image(), field + ".silhouette.image");
      if (!image.ok()) return image.status();
      ex.silhouette = *image;
    } else if (in.has_scan()) {
      const v1::ScanExample& s = in.scan();
      Result<ScanFromWire> scan = ScanFromProto(s.scan(), limits, field + ".scan.scan");
      if (!scan.ok()) return scan.status();
      ex.scan = scan->scan;
      for (int v = 0; v < s.views_size(); ++v) {
        Result<Eigen::Isometry3d> view =
            PoseFromProto(s.views(v), field + ".scan.views[" + std::to_string(v) + "]");
        if (!view.ok()) return view.status();
        ex.views.push_back(*view);
      }
      if (s.has_box()) {
        const auto& lo = s.box().min();
        const auto& hi = s.box().max();
        if (!(lo.x() < hi.x() && lo.y() < hi.y() && lo.z() < hi.z())) {
          return Status::InvalidArgument(field + ".scan.box: min must be below max on every axis");
        }
        ex.marked = MarkPointsInBox(ex.scan, {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
      } else if (s.has_indices()) {
        Result<std::vector<uint8_t>> marked =
            MarkWireInstances(ex.scan, *scan, {&s.indices()}, field + ".scan.indices");
        if (!marked.ok()) return marked.status();
        ex.marked = std::move(marked).value();
      } else if (s.has_instances()) {
        std::vector<const v1::PointIndices*> lists;
        for (const v1::PointIndices& list : s.instances().instances()) lists.push_back(&list);
        Result<std::vector<uint8_t>> marked =
            MarkWireInstances(ex.scan, *scan, lists, field + ".scan.instances");
        if (!marked.ok()) return marked.status();
        ex.marked = std::move(marked).value();
      } else if (s.has_labels()) {
        Result<std::vector<uint8_t>> marked =
            MarkWireLabels(ex.scan, *scan, s.labels(), field + ".scan.labels");
        if (!marked.ok()) return marked.status();
        ex.marked = std::move(marked).value();
      } else if (s.has_mask()) {
        Result<cv::Mat1b> mask = GrayImageFromProto(s.mask(), field + ".scan.mask");
        if (!mask.ok()) return mask.status();
        Result<std::vector<uint8_t>> marked = MarkPointsUnderMask(ex.scan, *mask, segmenter);
        if (!marked.ok()) return marked.status().WithPrefix(field + ".scan.mask");
        ex.marked = std::move(marked).value();
      } else {
        return Status::InvalidArgument(
            field + ".scan: one of mask, box, indices, instances or labels must mark the object");
      }
    } else {
      return Status::InvalidArgument(field + ": neither scan nor silhouette is set");
    }
    examples.push_back(std::move(ex));
  }
  return examples;
}

}  // namespace silhouette
