#include "server/core/example_marking.h"

#include "silhouette/detect/example_labeller.h"

namespace silhouette {
namespace {

constexpr int kMaxInstances = 255;  // a cell's instance is one byte

// How a marking numbers the points: as cell_of_point lists them, else as the scan's
// cells. InvalidArgument for a cell_of_point entry that is no cell of the scan.
class PointNumbering {
 public:
  static Result<PointNumbering> Of(const Scan& scan, const std::vector<int>& cell_of_point,
                                   const std::string& field) {
    for (size_t i = 0; i < cell_of_point.size(); ++i) {
      if (cell_of_point[i] < -1 || cell_of_point[i] >= scan.size()) {
        return Status::InvalidArgument(field + ": point " + std::to_string(i) + " has cell " +
                                       std::to_string(cell_of_point[i]) + ", outside the scan's " +
                                       std::to_string(scan.size()) + " cells");
      }
    }
    return PointNumbering(scan, cell_of_point);
  }

  int64_t points() const { return points_; }
  // The cell of point i (0 <= i < points()), -1 for none.
  int64_t CellOf(int64_t i) const {
    return cell_of_point_.empty() ? i : cell_of_point_[static_cast<size_t>(i)];
  }

 private:
  PointNumbering(const Scan& scan, const std::vector<int>& cell_of_point)
      : cell_of_point_(cell_of_point),
        points_(cell_of_point.empty() ? scan.size() : static_cast<int64_t>(cell_of_point.size())) {}

  const std::vector<int>& cell_of_point_;
  int64_t points_;
};

// Instance k + 1 for the points of lists[k]. `one_object`: a single list, named `field`
// itself rather than field[0].
Result<std::vector<uint8_t>> MarkInstances(const Scan& scan, const PointNumbering& numbering,
                                           const std::vector<const std::vector<int64_t>*>& lists,
                                           bool one_object, const std::string& field) {
  if (lists.empty()) return Status::InvalidArgument(field + ": no instance given");
  if (static_cast<int>(lists.size()) > kMaxInstances) {
    return Status::InvalidArgument(field + ": " + std::to_string(lists.size()) +
                                   " instances, at most " + std::to_string(kMaxInstances));
  }
  std::vector<uint8_t> marked(static_cast<size_t>(scan.size()), 0);
  for (size_t k = 0; k < lists.size(); ++k) {
    const std::string where = one_object ? field : field + "[" + std::to_string(k) + "]";
    if (lists[k]->empty()) return Status::InvalidArgument(where + ": no point index");
    for (int64_t index : *lists[k]) {
      if (index < 0 || index >= numbering.points()) {
        return Status::InvalidArgument(where + ": index " + std::to_string(index) +
                                       " outside the scan's " + std::to_string(numbering.points()) +
                                       " points");
      }
      // A point without a return has no cell (organized by ring): nothing to mark.
      const int64_t at = numbering.CellOf(index);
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

Result<std::vector<uint8_t>> MarkLabels(const Scan& scan, const PointNumbering& numbering,
                                        const std::vector<uint32_t>& labels,
                                        const std::string& field) {
  if (static_cast<int64_t>(labels.size()) != numbering.points()) {
    return Status::InvalidArgument(field + ": " + std::to_string(labels.size()) +
                                   " labels for a scan of " + std::to_string(numbering.points()) +
                                   " points (one per point)");
  }
  std::vector<uint8_t> marked(static_cast<size_t>(scan.size()), 0);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] > kMaxInstances) {
      return Status::InvalidArgument(field + "[" + std::to_string(i) + "]: instance " +
                                     std::to_string(labels[i]) + " above " +
                                     std::to_string(kMaxInstances));
    }
    const int64_t at = numbering.CellOf(static_cast<int64_t>(i));
    if (at >= 0) marked[static_cast<size_t>(at)] = static_cast<uint8_t>(labels[i]);
  }
  return marked;
}

}  // namespace

Result<std::vector<uint8_t>> MarkCells(const Scan& scan, const std::vector<int>& cell_of_point,
                                       const Marking& marking, const Segmenter& segmenter,
                                       const std::string& field) {
  if (const auto* box = std::get_if<MarkedBox>(&marking)) {
    // Written so that a NaN corner fails too.
    if (!(box->min_m.array() < box->max_m.array()).all()) {
      return Status::InvalidArgument(field + ".box: min must be below max on every axis");
    }
    return MarkPointsInBox(scan, box->min_m, box->max_m);
  }
  if (const auto* mask = std::get_if<MarkedMask>(&marking)) {
    Result<std::vector<uint8_t>> marked = MarkPointsUnderMask(scan, mask->mask, segmenter);
    if (!marked.ok()) return marked.status().WithPrefix(field + ".mask");
    return marked;
  }
  if (std::holds_alternative<std::monostate>(marking)) {
    return Status::InvalidArgument(
        field + ": one of mask, box, indices, instances or labels must mark the object");
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const PointNumbering numbering,
                              PointNumbering::Of(scan, cell_of_point, field));
  if (const auto* one = std::get_if<MarkedIndices>(&marking)) {
    return MarkInstances(scan, numbering, {&one->indices}, true, field + ".indices");
  }
  if (const auto* several = std::get_if<MarkedInstances>(&marking)) {
    std::vector<const std::vector<int64_t>*> lists;
    for (const std::vector<int64_t>& list : several->instances) lists.push_back(&list);
    return MarkInstances(scan, numbering, lists, false, field + ".instances");
  }
  return MarkLabels(scan, numbering, std::get<MarkedLabels>(marking).labels, field + ".labels");
}

}  // namespace silhouette
