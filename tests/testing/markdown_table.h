// Reading back the markdown tables the tools print, for the command tests, and comparing
// their figures with those of a known run.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace silhouette::testing {

// The cells of one table row "| a | b |", trimmed of spaces: {"a", "b"}. Text before
// the first bar is dropped, and so is the empty cell after the last bar.
std::vector<std::string> MarkdownCells(const std::string& line);

// The lines of `text` that start with `prefix`, in order.
std::vector<std::string> LinesStartingWith(const std::string& text, const std::string& prefix);

// The rows of the first table after the line of `text` that contains `heading` (the
// lines starting "|" up to the next line that does not), without the table's header
// and separator; empty when there is no such heading.
std::vector<std::vector<std::string>> MarkdownTableAfter(const std::string& text,
                                                         const std::string& heading);

// Cells `columns` of each row joined by " | " (e.g. the figures of a table without its
// time columns): one string per row.
std::vector<std::string> JoinColumns(const std::vector<std::vector<std::string>>& rows,
                                     const std::vector<int>& columns);

// JoinColumns of the table MarkdownTableAfter(text, heading): the figures a command test
// compares with FiguresMatch.
std::vector<std::string> TableFigures(const std::string& text, const std::string& heading,
                                      const std::vector<int>& columns);

// Success when `printed` shows the figures of `known`: the same text around the
// numbers, whole numbers (counts) equal, and each number with decimals within one unit
// of its last printed digit (a value on a rounding boundary that another compiler moves
// in its last bits still matches; any change of the figure beyond that does not).
::testing::AssertionResult FiguresMatch(const std::string& printed, const std::string& known);
// The same for every line; the numbers of lines must agree too.
::testing::AssertionResult FiguresMatch(const std::vector<std::string>& printed,
                                        const std::vector<std::string>& known);

}  // namespace silhouette::testing
