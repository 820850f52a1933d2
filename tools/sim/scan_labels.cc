#include "tools/sim/scan_labels.h"

#include <fstream>
#include <sstream>

namespace silhouette::sim {

Status WriteLabels(const SyntheticScan& scan, const std::string& path) {
  std::vector<int> cells(scan.scan.points.size());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<int>(i);
  return WriteLabels(scan, cells, path);
}

std::vector<int> RingFileCells(const Scan& scan) {
  std::vector<int> cells;
  for (int col = 0; col < scan.width; ++col) {
    for (int row = 0; row < scan.height; ++row) {
      if (scan.IsValid(scan.Index(row, col))) cells.push_back(scan.Index(row, col));
    }
  }
  return cells;
}

Status WriteLabels(const SyntheticScan& scan, const std::vector<int>& cells,
                   const std::string& path) {
  const size_t n = scan.scan.points.size();
  if (scan.kind.size() != n || scan.instance.size() != n) {
    return Status::InvalidArgument("WriteLabels: kind/instance do not match the scan's cells");
  }
  for (size_t k = 0; k < cells.size(); ++k) {
    if (cells[k] < 0 || static_cast<size_t>(cells[k]) >= n) {
      return Status::InvalidArgument("WriteLabels: cells[" + std::to_string(k) +
                                     "] = " + std::to_string(cells[k]) + " is outside the grid");
    }
  }
  std::ofstream out(path);
  if (!out.good()) return Status::Internal(path + ": cannot write");
  for (const int cell : cells) {
    const size_t i = static_cast<size_t>(cell);
    const int32_t id = scan.instance[i];
    if (id < 0 || static_cast<size_t>(id) >= scan.instance_class.size()) {
      return Status::InvalidArgument("WriteLabels: cell " + std::to_string(i) + " has instance " +
                                     std::to_string(id) + " without a class");
    }
    out << static_cast<int>(scan.kind[i]) << ' ' << id << ' '
        << (id == 0 ? std::string("-") : scan.instance_class[id]) << '\n';
  }
  out.flush();
  if (!out.good()) return Status::Internal(path + ": write failed");
  return Status::Ok();
}

Result<std::vector<CellLabel>> ReadLabels(const std::string& path) {
  std::ifstream in(path);
  if (!in.good()) return Status::NotFound(path + ": cannot open");
  std::vector<CellLabel> labels;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream fields(line);
    int kind = -1;
    CellLabel label;
    std::string extra;
    if (!(fields >> kind >> label.instance >> label.class_name) || (fields >> extra) || kind < 0 ||
        kind > static_cast<int>(SurfaceKind::kObject) || label.instance < 0) {
      return Status::DataLoss(path + ":" + std::to_string(line_no) +
                              ": expected \"<kind 0-4> <instance >= 0> <class>\"");
    }
    label.kind = static_cast<SurfaceKind>(kind);
    labels.push_back(std::move(label));
  }
  return labels;
}

}  // namespace silhouette::sim
