#include "server/request_convert.h"

#include <string>

#include "silhouette/detect/example_labeller.h"

namespace silhouette {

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
        std::vector<int64_t> indices;
        indices.reserve(s.indices().indices_size());
        for (int64_t wire : s.indices().indices()) {
          if (wire < 0 || wire >= scan->wire_points) {
            return Status::InvalidArgument(field + ".scan.indices: index " + std::to_string(wire) +
                                           " outside the scan's " +
                                           std::to_string(scan->wire_points) + " points");
          }
          // A point without a return has no cell (organized by ring): nothing to mark.
          const int64_t cell = scan->WireToScanIndex(wire);
          if (cell >= 0) indices.push_back(cell);
        }
        Result<std::vector<uint8_t>> marked = MarkPointIndices(ex.scan, indices);
        if (!marked.ok()) return marked.status().WithPrefix(field + ".scan.indices");
        ex.marked = std::move(marked).value();
      } else if (s.has_mask()) {
        Result<cv::Mat1b> mask = GrayImageFromProto(s.mask(), field + ".scan.mask");
        if (!mask.ok()) return mask.status();
        Result<std::vector<uint8_t>> marked = MarkPointsUnderMask(ex.scan, *mask, segmenter);
        if (!marked.ok()) return marked.status().WithPrefix(field + ".scan.mask");
        ex.marked = std::move(marked).value();
      } else {
        return Status::InvalidArgument(field +
                                       ".scan: one of mask, box or indices must mark the object");
      }
    } else {
      return Status::InvalidArgument(field + ": neither scan nor silhouette is set");
    }
    examples.push_back(std::move(ex));
  }
  return examples;
}

}  // namespace silhouette
