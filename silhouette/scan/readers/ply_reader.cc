// PLY reader: header of elements and properties, then ascii or binary_little_endian
// data. Only the vertex element's x y z are kept; elements before it are skipped
// instance by instance (lists included), elements after it are not read.
#include <climits>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette {
namespace {

using internal::LineCursor;
using internal::LineError;
using internal::Quote;

// A list longer than this is taken as corruption (meshes have 3-4 indices per face).
constexpr int64_t kMaxListLength = 1 << 20;

enum class Kind { kInt, kUint, kFloat };
struct PlyType {
  int size = 0;  // 0: unknown name
  Kind kind = Kind::kInt;
};

PlyType TypeFromName(std::string_view n) {
  if (n == "char" || n == "int8") return {1, Kind::kInt};
  if (n == "uchar" || n == "uint8") return {1, Kind::kUint};
  if (n == "short" || n == "int16") return {2, Kind::kInt};
  if (n == "ushort" || n == "uint16") return {2, Kind::kUint};
  if (n == "int" || n == "int32") return {4, Kind::kInt};
  if (n == "uint" || n == "uint32") return {4, Kind::kUint};
  if (n == "float" || n == "float32") return {4, Kind::kFloat};
  if (n == "double" || n == "float64") return {8, Kind::kFloat};
  return {};
}

struct PlyProperty {
  std::string name;
  PlyType type;  // value type (list items for a list)
  bool list = false;
  PlyType count_type;  // lists only
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  int64_t line = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  bool ascii = true;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;
  int64_t header_lines = 0;
  int vertex = -1;            // element index
  int xyz[3] = {-1, -1, -1};  // property index in the vertex element
  int ring = -1;              // property index of the beam id, -1 when absent
};

Result<PlyHeader> ParseHeader(const std::string& path, std::string_view text) {
  PlyHeader h;
  LineCursor cursor(text);
  std::string_view line;
  std::string_view tok[6];
  if (!cursor.Next(&line) || internal::SplitTokens(line, tok, 6) != 1 || tok[0] != "ply") {
    return LineError(path, 1, "not a PLY file: first line is not 'ply'");
  }
  bool have_format = false, have_end = false;
  while (!have_end && cursor.Next(&line)) {
    const int64_t ln = cursor.line_number();
    const int nt = internal::SplitTokens(line, tok, 6);
    if (nt == 0) continue;
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (nt != 3) return LineError(path, ln, "bad header: expected 'format <type> <version>'");
      if (tok[1] == "ascii") {
        h.ascii = true;
      } else if (tok[1] == "binary_little_endian") {
        h.ascii = false;
      } else if (tok[1] == "binary_big_endian") {
        return Status::Unimplemented(path + ": line " + std::to_string(ln) +
                                     ": binary_big_endian PLY is not supported");
      } else {
        return LineError(path, ln, "bad header: unknown format " + Quote(tok[1]));
      }
      have_format = true;
    } else if (key == "element") {
      int64_t count;
      if (nt != 3 || !internal::ParseInt64(tok[2], &count) || count < 0) {
        return LineError(path, ln, "bad header: expected 'element <name> <count>'");
      }
      h.elements.push_back(PlyElement{std::string(tok[1]), count, ln, {}});
    } else if (key == "property") {
      if (h.elements.empty()) return LineError(path, ln, "bad header: property before element");
      PlyProperty p;
      if (nt >= 2 && tok[1] == "list") {
        if (nt != 5)
          return LineError(path, ln,
                           "bad header: expected 'property list <count type> <type> <name>'");
        p.list = true;
        p.count_type = TypeFromName(tok[2]);
        p.type = TypeFromName(tok[3]);
        p.name = std::string(tok[4]);
        if (p.count_type.size == 0 || p.count_type.kind == Kind::kFloat) {
          return LineError(path, ln, "bad header: list count type " + Quote(tok[2]));
        }
        if (p.type.size == 0)
          return LineError(path, ln, "bad header: unknown type " + Quote(tok[3]));
      } else {
        if (nt != 3) return LineError(path, ln, "bad header: expected 'property <type> <name>'");
        p.type = TypeFromName(tok[1]);
        p.name = std::string(tok[2]);
        if (p.type.size == 0)
          return LineError(path, ln, "bad header: unknown type " + Quote(tok[1]));
      }
      h.elements.back().props.push_back(p);
    } else if (key == "end_header") {
      have_end = true;
    } else {
      return LineError(path, ln, "bad header: unknown keyword " + Quote(key));
    }
  }
  h.header_lines = cursor.line_number();
  if (!have_end) return LineError(path, h.header_lines, "bad header: no end_header line");
  if (!have_format) return LineError(path, h.header_lines, "bad header: no format line");
  h.data_offset = cursor.position();
  for (size_t e = 0; e < h.elements.size() && h.vertex < 0; ++e) {
    if (h.elements[e].name == "vertex") h.vertex = static_cast<int>(e);
  }
  if (h.vertex < 0) return LineError(path, h.header_lines, "bad header: no 'element vertex'");
  const PlyElement& v = h.elements[h.vertex];
  if (v.count > INT_MAX) return LineError(path, v.line, "bad header: too many vertices");
  for (size_t p = 0; p < v.props.size(); ++p) {
    for (int a = 0; a < 3; ++a) {
      if (v.props[p].name == std::string(1, static_cast<char>('x' + a))) {
        h.xyz[a] = static_cast<int>(p);
      }
    }
    if (v.props[p].name == "ring") {
      if (v.props[p].list || v.props[p].type.kind == Kind::kFloat) {
        return LineError(path, v.line, "bad header: vertex property ring must be an integer type");
      }
      h.ring = static_cast<int>(p);
    }
  }
  for (int a = 0; a < 3; ++a) {
    const std::string name(1, static_cast<char>('x' + a));
    if (h.xyz[a] < 0) return LineError(path, v.line, "bad header: vertex has no property " + name);
    const PlyProperty& p = v.props[h.xyz[a]];
    if (p.list || p.type.kind != Kind::kFloat) {
      return LineError(path, v.line,
                       "bad header: vertex property " + name + " must be float or double");
    }
  }
  return h;
}

// ---- ascii: a token stream over lines (PLY does not require one instance per line).
class TokenStream {
 public:
  TokenStream(std::string_view text, int64_t first_line) : cursor_(text), first_line_(first_line) {}
  bool Next(std::string_view* tok) {
    for (;;) {
      while (pos_ < line_.size() && internal::IsSpace(line_[pos_])) ++pos_;
      if (pos_ < line_.size()) break;
      if (!cursor_.Next(&line_)) return false;
      pos_ = 0;
    }
    const size_t begin = pos_;
    while (pos_ < line_.size() && !internal::IsSpace(line_[pos_])) ++pos_;
    *tok = line_.substr(begin, pos_ - begin);
    return true;
  }
  int64_t line() const { return first_line_ + cursor_.line_number(); }

 private:
  LineCursor cursor_;
  int64_t first_line_;
  std::string_view line_;
  size_t pos_ = 0;
};

Status ReadAscii(const std::string& path, std::string_view text, const PlyHeader& h,
                 std::vector<Eigen::Vector3f>* points, std::vector<int64_t>* rings) {
  TokenStream ts(text.substr(h.data_offset), h.header_lines);
  std::string_view tok;
  auto truncated = [&](const PlyElement& e, int64_t i) {
    return Status::DataLoss(path + ": line " + std::to_string(ts.line()) + ": truncated in " +
                            e.name + " " + std::to_string(i) + " of " + std::to_string(e.count));
  };
  const int64_t remaining = static_cast<int64_t>(text.size() - h.data_offset);
  for (int e = 0; e <= h.vertex; ++e) {
    const PlyElement& el = h.elements[e];
    // Each instance takes at least two bytes per property: refuse impossible counts.
    const int64_t min_bytes = 2 * std::max<int64_t>(1, static_cast<int64_t>(el.props.size()));
    if (el.count > (remaining + 1) / min_bytes) {
      return Status::DataLoss(path + ": line " + std::to_string(el.line) +
                              ": truncated: " + std::to_string(el.count) + " " + el.name +
                              " instances cannot fit in " + std::to_string(remaining) + " bytes");
    }
    if (e == h.vertex) points->reserve(static_cast<size_t>(el.count));
    for (int64_t i = 0; i < el.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (size_t p = 0; p < el.props.size(); ++p) {
        const PlyProperty& prop = el.props[p];
        if (!ts.Next(&tok)) return truncated(el, i);
        if (prop.list) {
          int64_t n;
          if (!internal::ParseInt64(tok, &n) || n < 0 || n > kMaxListLength) {
            return LineError(path, ts.line(), "bad list length " + Quote(tok));
          }
          for (int64_t k = 0; k < n; ++k) {
            if (!ts.Next(&tok)) return truncated(el, i);
          }
          continue;
        }
        if (e != h.vertex) continue;
        if (static_cast<int>(p) == h.ring) {
          int64_t id;
          if (!internal::ParseInt64(tok, &id)) {
            return LineError(path, ts.line(), "ring " + Quote(tok) + " is not an integer");
          }
          rings->push_back(id);
        }
        for (int a = 0; a < 3; ++a) {
          if (static_cast<int>(p) == h.xyz[a] && !internal::ParseDouble(tok, &xyz[a])) {
            return LineError(path, ts.line(), "non-numeric token " + Quote(tok));
          }
        }
      }
      if (e == h.vertex) {
        points->emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                             static_cast<float>(xyz[2]));
      }
    }
  }
  return Status::Ok();
}

// ---- binary_little_endian
// An integer of type t (lists' counts, the ring id).
int64_t LoadCount(const char* p, PlyType t) {
  switch (t.size) {
    case 1:
      return t.kind == Kind::kUint ? internal::LoadLE<uint8_t>(p) : internal::LoadLE<int8_t>(p);
    case 2:
      return t.kind == Kind::kUint ? internal::LoadLE<uint16_t>(p) : internal::LoadLE<int16_t>(p);
    default:
      return t.kind == Kind::kUint ? internal::LoadLE<uint32_t>(p) : internal::LoadLE<int32_t>(p);
  }
}

Status ReadBinary(const std::string& path, std::string_view data, const PlyHeader& h,
                  std::vector<Eigen::Vector3f>* points, std::vector<int64_t>* rings) {
  const int64_t size = static_cast<int64_t>(data.size());
  int64_t pos = static_cast<int64_t>(h.data_offset);
  for (int e = 0; e <= h.vertex; ++e) {
    const PlyElement& el = h.elements[e];
    int64_t fixed = 0;  // bytes per instance without list items
    bool has_list = false;
    for (const PlyProperty& p : el.props) {
      fixed += p.list ? p.count_type.size : p.type.size;
      has_list |= p.list;
    }
    if (fixed > 0 && el.count > (size - pos) / fixed) {
      return internal::ByteError(path, size,
                                 "truncated: " + std::to_string(el.count) + " " + el.name +
                                     " instances of >= " + std::to_string(fixed) +
                                     " bytes from offset " + std::to_string(pos));
    }
    if (!has_list && e != h.vertex) {
      pos += el.count * fixed;
      continue;
    }
    if (e == h.vertex) points->reserve(static_cast<size_t>(el.count));
    for (int64_t i = 0; i < el.count; ++i) {
      float xyz[3] = {0, 0, 0};
      for (size_t p = 0; p < el.props.size(); ++p) {
        const PlyProperty& prop = el.props[p];
        if (prop.list) {
          if (size - pos < prop.count_type.size) {
            return internal::ByteError(path, pos, "truncated list length in " + el.name);
          }
          const int64_t n = LoadCount(data.data() + pos, prop.count_type);
          if (n < 0 || n > kMaxListLength) {
            return internal::ByteError(path, pos, "bad list length " + std::to_string(n));
          }
          pos += prop.count_type.size;
          if (n * prop.type.size > size - pos) {
            return internal::ByteError(path, pos, "truncated list in " + el.name);
          }
          pos += n * prop.type.size;
          continue;
        }
        if (size - pos < prop.type.size) {
          return internal::ByteError(path, pos,
                                     "truncated in " + el.name + " " + std::to_string(i) + " of " +
                                         std::to_string(el.count));
        }
        if (e == h.vertex && static_cast<int>(p) == h.ring) {
          rings->push_back(LoadCount(data.data() + pos, prop.type));
        }
        for (int a = 0; a < 3; ++a) {
          if (e == h.vertex && static_cast<int>(p) == h.xyz[a]) {
            xyz[a] = prop.type.size == 8
                         ? static_cast<float>(internal::LoadLE<double>(data.data() + pos))
                         : internal::LoadLE<float>(data.data() + pos);
          }
        }
        pos += prop.type.size;
      }
      if (e == h.vertex) points->emplace_back(xyz[0], xyz[1], xyz[2]);
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Scan> ReadPly(const std::string& path, std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(path));
  return ParsePly(data, path, cell_of_file_point);
}

Result<Scan> ParsePly(std::string_view data, const std::string& path,
                      std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(PlyHeader h, ParseHeader(path, data));
  std::vector<Eigen::Vector3f> points;
  std::vector<int64_t> ring_ids;
  if (h.ascii) {
    SILHOUETTE_RETURN_IF_ERROR(ReadAscii(path, data, h, &points, &ring_ids));
  } else {
    SILHOUETTE_RETURN_IF_ERROR(ReadBinary(path, data, h, &points, &ring_ids));
  }
  if (points.empty()) return Status::InvalidArgument(path + ": no vertices");
  if (h.ring < 0) return internal::OrganizeList(points, nullptr, path, cell_of_file_point);
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<int> rings, internal::CheckRingIds(ring_ids, path));
  return internal::OrganizeList(points, &rings, path, cell_of_file_point);
}

}  // namespace silhouette
