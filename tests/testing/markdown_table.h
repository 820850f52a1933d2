// Reading back the markdown tables the tools print, for the command tests.
#pragma once

#include <string>
#include <vector>

namespace silhouette::testing {

// The cells of one table row "| a | b |", trimmed of spaces: {"a", "b"}. Text before
// the first bar is dropped, and so is the empty cell after the last bar.
std::vector<std::string> MarkdownCells(const std::string& line);

}  // namespace silhouette::testing
