#include "server/grpc/request_convert.h"

#include <string>

namespace silhouette {
namespace {

std::vector<int64_t> Indices(const v1::PointIndices& list) {
  return {list.indices().begin(), list.indices().end()};
}

// The scan cell of each wire point, for markings that number the points as sent; empty
// when that is the scan's own order.
std::vector<int> CellOfWirePoint(const ScanFromWire& wire) {
  if (!wire.rows_flipped && wire.cell_of_wire.empty()) return {};
  std::vector<int> cells(static_cast<size_t>(wire.wire_points));
  for (int64_t i = 0; i < wire.wire_points; ++i) {
    cells[static_cast<size_t>(i)] = static_cast<int>(wire.WireToScanIndex(i));
  }
  return cells;
}

// The wire's marking as it is, into ex->marking (and ex->cell_of_point); the core
// resolves it (example_marking.h).
Status MarkingFromProto(const v1::ScanExample& s, const ScanFromWire& wire,
                        const std::string& field, ServiceCore::Example* ex) {
  switch (s.marking_case()) {
    case v1::ScanExample::kBox: {
      const auto& lo = s.box().min();
      const auto& hi = s.box().max();
      ex->marking = MarkedBox{{lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}};
      return Status::Ok();
    }
    case v1::ScanExample::kMask: {
      SILHOUETTE_ASSIGN_OR_RETURN(cv::Mat1b mask, GrayImageFromProto(s.mask(), field + ".mask"));
      ex->marking = MarkedMask{std::move(mask)};
      return Status::Ok();
    }
    case v1::ScanExample::kIndices:
      ex->marking = MarkedIndices{Indices(s.indices())};
      break;
    case v1::ScanExample::kInstances: {
      MarkedInstances instances;
      for (const v1::PointIndices& list : s.instances().instances()) {
        instances.instances.push_back(Indices(list));
      }
      ex->marking = std::move(instances);
      break;
    }
    case v1::ScanExample::kLabels:
      ex->marking = MarkedLabels{{s.labels().labels().begin(), s.labels().labels().end()}};
      break;
    case v1::ScanExample::MARKING_NOT_SET:
      return Status::Ok();  // the core refuses it, naming the field
  }
  // Indices and labels number the points as sent.
  ex->cell_of_point = CellOfWirePoint(wire);
  return Status::Ok();
}

}  // namespace

Result<std::vector<ServiceCore::Example>> ExamplesFromProto(const v1::AddExamplesRequest& request,
                                                            const ConvertLimits& limits) {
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
      Result<ScanFromWire> scan = ScanFromCloudOrFile(
          s.has_scan() ? &s.scan() : nullptr, s.has_scan_file() ? &s.scan_file() : nullptr, limits,
          field + ".scan.scan", field + ".scan.scan_file");
      if (!scan.ok()) return scan.status();
      for (int v = 0; v < s.views_size(); ++v) {
        Result<Eigen::Isometry3d> view =
            PoseFromProto(s.views(v), field + ".scan.views[" + std::to_string(v) + "]");
        if (!view.ok()) return view.status();
        ex.views.push_back(*view);
      }
      SILHOUETTE_RETURN_IF_ERROR(MarkingFromProto(s, *scan, field + ".scan", &ex));
      ex.scan = std::move(scan->scan);
    } else {
      return Status::InvalidArgument(field + ": neither scan nor silhouette is set");
    }
    examples.push_back(std::move(ex));
  }
  return examples;
}

}  // namespace silhouette
