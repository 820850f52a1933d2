#include "tests/testing/markdown_table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>

namespace silhouette::testing {

std::vector<std::string> MarkdownCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  std::getline(s, cell, '|');  // before the first bar
  while (std::getline(s, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!cells.empty() && cells.back().empty()) cells.pop_back();
  return cells;
}

std::vector<std::string> LinesStartingWith(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  }
  return out;
}

std::vector<std::vector<std::string>> MarkdownTableAfter(const std::string& text,
                                                         const std::string& heading) {
  std::vector<std::vector<std::string>> rows;
  const size_t at = text.find(heading);
  if (at == std::string::npos) return rows;
  std::istringstream lines(text.substr(at));
  std::string line;
  bool in_table = false;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (line.rfind("|", 0) == 0) {
      in_table = true;
      if (line.find("---") == std::string::npos) rows.push_back(MarkdownCells(line));
    } else if (in_table) {
      break;
    }
  }
  if (!rows.empty()) rows.erase(rows.begin());  // the header
  return rows;
}

std::vector<std::string> JoinColumns(const std::vector<std::vector<std::string>>& rows,
                                     const std::vector<int>& columns) {
  std::vector<std::string> out;
  for (const std::vector<std::string>& row : rows) {
    std::string joined;
    for (int c : columns) {
      if (!joined.empty()) joined += " | ";
      joined += c < static_cast<int>(row.size()) ? row[c] : "<missing>";
    }
    out.push_back(joined);
  }
  return out;
}

std::vector<std::string> TableFigures(const std::string& text, const std::string& heading,
                                      const std::vector<int>& columns) {
  return JoinColumns(MarkdownTableAfter(text, heading), columns);
}

namespace {

// `s` cut into numbers ("-12", "0.455") and the text between them, in order.
std::vector<std::string> Tokens(const std::string& s) {
  static const std::regex number(R"(-?[0-9]+(\.[0-9]+)?)");
  std::vector<std::string> tokens;
  size_t last = 0;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), number); it != std::sregex_iterator();
       ++it) {
    const size_t at = static_cast<size_t>(it->position());
    if (at > last) tokens.push_back(s.substr(last, at - last));
    tokens.push_back(it->str());
    last = at + it->str().size();
  }
  if (last < s.size()) tokens.push_back(s.substr(last));
  return tokens;
}

bool IsNumber(const std::string& token) {
  return !token.empty() && (std::isdigit(static_cast<unsigned char>(token.back())) != 0);
}

}  // namespace

::testing::AssertionResult FiguresMatch(const std::string& printed, const std::string& known) {
  const std::vector<std::string> p = Tokens(printed), k = Tokens(known);
  bool same = p.size() == k.size();
  for (size_t i = 0; same && i < k.size(); ++i) {
    const size_t dot = k[i].find('.');
    if (!IsNumber(k[i]) || !IsNumber(p[i]) || dot == std::string::npos) {
      same = p[i] == k[i];  // text, and whole numbers, exactly
      continue;
    }
    const double unit = std::pow(10.0, -static_cast<double>(k[i].size() - dot - 1));
    same = std::abs(std::strtod(p[i].c_str(), nullptr) - std::strtod(k[i].c_str(), nullptr)) <=
           unit * (1 + 1e-9);
  }
  if (same) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "printed \"" << printed << "\", known \"" << known << "\"";
}

::testing::AssertionResult FiguresMatch(const std::vector<std::string>& printed,
                                        const std::vector<std::string>& known) {
  ::testing::AssertionResult all = ::testing::AssertionSuccess();
  bool ok = printed.size() == known.size();
  if (!ok)
    all = ::testing::AssertionFailure() << printed.size() << " lines, known " << known.size();
  for (size_t i = 0; i < std::min(printed.size(), known.size()); ++i) {
    const ::testing::AssertionResult line = FiguresMatch(printed[i], known[i]);
    if (line) continue;
    if (ok) all = ::testing::AssertionFailure();
    ok = false;
    all << "\n  line " << i << ": " << line.message();
  }
  return all;
}

}  // namespace silhouette::testing
