// PCD v0.7 reader (PCL's point cloud format): header, then DATA ascii, binary
// (array of structs) or binary_compressed (LZF, struct of arrays).
#include <lzf.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/scan/readers/scan_reader.h"

namespace silhouette {
namespace {

using internal::LineCursor;
using internal::LineError;
using internal::Quote;

// Guards against absurd headers before anything is allocated.
constexpr int kMaxFields = 4096;
constexpr int64_t kMaxCount = 1 << 20;
constexpr int64_t kMaxRecordBytes = 1 << 20;  // PCL's largest (VFH) is 1,232

struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int64_t count = 1;
  int64_t offset = 0;  // bytes from the start of a point record
};

enum class PcdData { kAscii, kBinary, kCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  int64_t width = -1, height = 1, points = -1;
  Pose viewpoint;
  PcdData data = PcdData::kAscii;
  size_t data_offset = 0;  // first byte after the DATA line
  int64_t data_line = 0;   // line number of the DATA line
  int64_t record_size = 0;
  int64_t values_per_point = 0;  // ascii tokens per point
  int xyz[3] = {-1, -1, -1};     // field index of x, y, z
  int ring = -1;                 // field index of the beam id, -1 when absent
};

Status ParseIntToken(const std::string& path, int64_t line, std::string_view key,
                     std::string_view tok, int64_t lo, int64_t hi, int64_t* value) {
  if (!internal::ParseInt64(tok, value) || *value < lo || *value > hi) {
    return LineError(path, line,
                     "bad header field " + std::string(key) + ": " + Quote(tok) +
                         " is not an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
  }
  return Status::Ok();
}

Result<PcdHeader> ParseHeader(const std::string& path, std::string_view text) {
  PcdHeader h;
  LineCursor cursor(text);
  std::string_view line;
  std::vector<std::string_view> tok(kMaxFields + 2);
  std::vector<int64_t> sizes, counts;
  std::vector<char> types;
  int64_t fields_line = 0;
  bool have_data = false;
  while (!have_data && cursor.Next(&line)) {
    const int64_t ln = cursor.line_number();
    const int nt = internal::SplitTokens(line, tok.data(), static_cast<int>(tok.size()));
    if (nt == 0 || tok[0].front() == '#') continue;
    if (nt > static_cast<int>(tok.size())) {
      return LineError(path, ln,
                       "header line has more than " + std::to_string(kMaxFields) + " values");
    }
    const std::string_view key = tok[0];
    const int nv = nt - 1;
    if (key == "VERSION") {
      continue;  // 0.7 and ".7" both occur in PCL's own data; the layout is the same
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (nv == 0) return LineError(path, ln, "bad header field FIELDS: no field names");
      h.fields.clear();
      for (int i = 1; i < nt; ++i) h.fields.push_back(PcdField{std::string(tok[i])});
      fields_line = ln;
    } else if (key == "SIZE") {
      sizes.clear();
      for (int i = 1; i < nt; ++i) {
        int64_t v;
        SILHOUETTE_RETURN_IF_ERROR(ParseIntToken(path, ln, key, tok[i], 1, 8, &v));
        if (v != 1 && v != 2 && v != 4 && v != 8) {
          return LineError(path, ln,
                           "bad header field SIZE: " + Quote(tok[i]) + " is not 1, 2, 4 or 8");
        }
        sizes.push_back(v);
      }
    } else if (key == "TYPE") {
      types.clear();
      for (int i = 1; i < nt; ++i) {
        if (tok[i].size() != 1 || (tok[i][0] != 'F' && tok[i][0] != 'I' && tok[i][0] != 'U')) {
          return LineError(path, ln,
                           "bad header field TYPE: " + Quote(tok[i]) + " is not F, I or U");
        }
        types.push_back(tok[i][0]);
      }
    } else if (key == "COUNT") {
      counts.clear();
      for (int i = 1; i < nt; ++i) {
        int64_t v;
        SILHOUETTE_RETURN_IF_ERROR(ParseIntToken(path, ln, key, tok[i], 1, kMaxCount, &v));
        counts.push_back(v);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (nv != 1) {
        return LineError(path, ln,
                         "bad header field " + std::string(key) + ": expected 1 value, got " +
                             std::to_string(nv));
      }
      int64_t* dst = key == "WIDTH" ? &h.width : key == "HEIGHT" ? &h.height : &h.points;
      SILHOUETTE_RETURN_IF_ERROR(ParseIntToken(path, ln, key, tok[1], 1, INT_MAX, dst));
    } else if (key == "VIEWPOINT") {
      double v[7];
      if (nv != 7) {
        return LineError(path, ln,
                         "bad header field VIEWPOINT: expected 7 values (tx ty tz qw qx "
                         "qy qz), got " +
                             std::to_string(nv));
      }
      for (int i = 0; i < 7; ++i) {
        if (!internal::ParseDouble(tok[i + 1], &v[i]) || !std::isfinite(v[i])) {
          return LineError(path, ln,
                           "bad header field VIEWPOINT: non-numeric token " + Quote(tok[i + 1]));
        }
      }
      const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (q.norm() < 1e-9) {
        return LineError(path, ln, "bad header field VIEWPOINT: zero quaternion");
      }
      h.viewpoint.position = Eigen::Vector3d(v[0], v[1], v[2]);
      h.viewpoint.orientation = q.normalized();
    } else if (key == "DATA") {
      if (nv != 1) return LineError(path, ln, "bad header field DATA: expected 1 value");
      if (tok[1] == "ascii") {
        h.data = PcdData::kAscii;
      } else if (tok[1] == "binary") {
        h.data = PcdData::kBinary;
      } else if (tok[1] == "binary_compressed") {
        h.data = PcdData::kCompressed;
      } else {
        return LineError(path, ln,
                         "unknown DATA type " + Quote(tok[1]) +
                             " (expected ascii, binary or binary_compressed)");
      }
      have_data = true;
      h.data_line = ln;
      h.data_offset = cursor.position();
    } else {
      return LineError(path, ln, "unknown header field " + Quote(key));
    }
  }
  const int64_t ln = have_data ? h.data_line : cursor.line_number();
  if (!have_data) return LineError(path, ln, "bad header: no DATA line");
  if (h.fields.empty()) return LineError(path, ln, "bad header: no FIELDS line");
  const size_t nf = h.fields.size();
  auto mismatch = [&](const char* what, size_t got) {
    return LineError(path, ln,
                     std::string("bad header: ") + what + " has " + std::to_string(got) +
                         " values but FIELDS (line " + std::to_string(fields_line) + ") has " +
                         std::to_string(nf));
  };
  if (sizes.size() != nf) return mismatch("SIZE", sizes.size());
  if (types.size() != nf) return mismatch("TYPE", types.size());
  if (counts.empty()) counts.assign(nf, 1);
  if (counts.size() != nf) return mismatch("COUNT", counts.size());
  if (h.width < 0) return LineError(path, ln, "bad header: no WIDTH line");
  if (h.width * h.height > INT_MAX) {
    return LineError(
        path, ln,
        "bad header: WIDTH*HEIGHT = " + std::to_string(h.width * h.height) + " points is too many");
  }
  if (h.points < 0) h.points = h.width * h.height;
  if (h.points != h.width * h.height) {
    return LineError(path, ln,
                     "bad header: POINTS " + std::to_string(h.points) +
                         " != WIDTH*HEIGHT = " + std::to_string(h.width * h.height));
  }
  for (size_t f = 0; f < nf; ++f) {
    PcdField& fd = h.fields[f];
    fd.size = static_cast<int>(sizes[f]);
    fd.type = types[f];
    fd.count = counts[f];
    fd.offset = h.record_size;
    h.record_size += fd.size * fd.count;
    h.values_per_point += fd.count;
    if (fd.type == 'F' && fd.size != 4 && fd.size != 8) {
      return LineError(
          path, ln,
          "bad header: field '" + fd.name + "' of TYPE F has SIZE " + std::to_string(fd.size));
    }
    for (int a = 0; a < 3; ++a) {
      if (fd.name == std::string(1, static_cast<char>('x' + a))) h.xyz[a] = static_cast<int>(f);
    }
    if (fd.name == "ring") {
      if (fd.type == 'F' || fd.count != 1) {
        return LineError(path, ln, "bad header: field 'ring' must be TYPE I or U, COUNT 1");
      }
      h.ring = static_cast<int>(f);
    }
  }
  if (h.record_size > kMaxRecordBytes) {
    return LineError(path, ln,
                     "bad header: a point record of " + std::to_string(h.record_size) +
                         " bytes exceeds " + std::to_string(kMaxRecordBytes));
  }
  for (int a = 0; a < 3; ++a) {
    const std::string name(1, static_cast<char>('x' + a));
    if (h.xyz[a] < 0) return LineError(path, ln, "bad header: no field '" + name + "'");
    const PcdField& fd = h.fields[h.xyz[a]];
    if (fd.type != 'F' || fd.count != 1) {
      return LineError(path, ln, "bad header: field '" + name + "' must be TYPE F, COUNT 1");
    }
  }
  return h;
}

float LoadCoord(const char* p, int size) {
  return size == 8 ? static_cast<float>(internal::LoadLE<double>(p)) : internal::LoadLE<float>(p);
}

// An integer field (TYPE I or U) of any size; uint64 values past int64 saturate.
int64_t LoadInteger(const char* p, const PcdField& f) {
  const bool u = f.type == 'U';
  switch (f.size) {
    case 1:
      return u ? internal::LoadLE<uint8_t>(p) : internal::LoadLE<int8_t>(p);
    case 2:
      return u ? internal::LoadLE<uint16_t>(p) : internal::LoadLE<int16_t>(p);
    case 4:
      return u ? internal::LoadLE<uint32_t>(p) : internal::LoadLE<int32_t>(p);
    default: {
      if (!u) return internal::LoadLE<int64_t>(p);
      const uint64_t v = internal::LoadLE<uint64_t>(p);
      return v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())
                 ? std::numeric_limits<int64_t>::max()
                 : static_cast<int64_t>(v);
    }
  }
}

// Index of field f's first value among a point's ascii tokens.
int64_t TokenOf(const PcdHeader& h, int field) {
  int64_t t = 0;
  for (int f = 0; f < field; ++f) t += h.fields[f].count;
  return t;
}

Status ReadAscii(const std::string& path, std::string_view text, const PcdHeader& h,
                 std::vector<Eigen::Vector3f>* points, std::vector<int64_t>* rings) {
  const int64_t n = h.points;
  const int64_t remaining = static_cast<int64_t>(text.size() - h.data_offset);
  // Each value takes at least two bytes ("0 "): refuse counts the file cannot hold.
  if (h.values_per_point > (remaining + 1) / 2 / n) {
    return Status::DataLoss(path + ": line " + std::to_string(h.data_line + 1) + ": truncated: " +
                            std::to_string(n) + " points of " + std::to_string(h.values_per_point) +
                            " values cannot fit in " + std::to_string(remaining) + " bytes");
  }
  int64_t token_of[3];
  for (int a = 0; a < 3; ++a) token_of[a] = TokenOf(h, h.xyz[a]);
  const int64_t ring_token = h.ring >= 0 ? TokenOf(h, h.ring) : -1;
  const int vpp = static_cast<int>(h.values_per_point);
  std::vector<std::string_view> tok(static_cast<size_t>(vpp) + 1);
  LineCursor cursor(text.substr(h.data_offset));
  std::string_view line;
  points->reserve(static_cast<size_t>(n));
  while (cursor.Next(&line)) {
    const int64_t ln = h.data_line + cursor.line_number();
    const int nt = internal::SplitTokens(line, tok.data(), vpp + 1);
    if (nt == 0) continue;
    if (static_cast<int64_t>(points->size()) == n) {
      return LineError(path, ln, "point count mismatch: data beyond POINTS " + std::to_string(n));
    }
    if (nt != vpp) {
      return LineError(path, ln,
                       "point count mismatch: expected " + std::to_string(vpp) +
                           " values per point, got " + std::to_string(nt));
    }
    double v[3];
    for (int a = 0; a < 3; ++a) {
      if (!internal::ParseDouble(tok[token_of[a]], &v[a])) {
        return LineError(path, ln, "non-numeric token " + Quote(tok[token_of[a]]));
      }
    }
    if (ring_token >= 0) {
      int64_t id;
      if (!internal::ParseInt64(tok[ring_token], &id)) {
        return LineError(path, ln, "ring " + Quote(tok[ring_token]) + " is not an integer");
      }
      rings->push_back(id);
    }
    points->emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]),
                         static_cast<float>(v[2]));
  }
  if (static_cast<int64_t>(points->size()) != n) {
    return Status::DataLoss(path + ": line " + std::to_string(h.data_line + cursor.line_number()) +
                            ": truncated: POINTS " + std::to_string(n) + " but only " +
                            std::to_string(points->size()) + " points of data");
  }
  return Status::Ok();
}

Status ReadBinary(const std::string& path, std::string_view data, const PcdHeader& h,
                  std::vector<Eigen::Vector3f>* points, std::vector<int64_t>* rings) {
  const int64_t n = h.points;
  const int64_t off = static_cast<int64_t>(h.data_offset);
  const int64_t remaining = static_cast<int64_t>(data.size()) - off;
  if (h.record_size > remaining / n) {
    return internal::ByteError(path, static_cast<int64_t>(data.size()),
                               "truncated: DATA binary needs " + std::to_string(n) + " x " +
                                   std::to_string(h.record_size) + " bytes from offset " +
                                   std::to_string(off) + ", file has " + std::to_string(remaining));
  }
  points->resize(static_cast<size_t>(n));
  const PcdField* f[3] = {&h.fields[h.xyz[0]], &h.fields[h.xyz[1]], &h.fields[h.xyz[2]]};
  for (int64_t i = 0; i < n; ++i) {
    const char* rec = data.data() + off + i * h.record_size;
    (*points)[i] = Eigen::Vector3f(LoadCoord(rec + f[0]->offset, f[0]->size),
                                   LoadCoord(rec + f[1]->offset, f[1]->size),
                                   LoadCoord(rec + f[2]->offset, f[2]->size));
    if (h.ring >= 0) {
      const PcdField& r = h.fields[h.ring];
      rings->push_back(LoadInteger(rec + r.offset, r));
    }
  }
  return Status::Ok();
}

Status ReadCompressed(const std::string& path, std::string_view data, const PcdHeader& h,
                      std::vector<Eigen::Vector3f>* points, std::vector<int64_t>* rings) {
  const int64_t n = h.points;
  const int64_t off = static_cast<int64_t>(h.data_offset);
  const int64_t file = static_cast<int64_t>(data.size());
  if (file - off < 8) {
    return internal::ByteError(path, off, "truncated: missing the compressed/uncompressed sizes");
  }
  const int64_t packed = internal::LoadLE<uint32_t>(data.data() + off);
  const int64_t unpacked = internal::LoadLE<uint32_t>(data.data() + off + 4);
  if (unpacked != n * h.record_size) {
    return internal::ByteError(path, off + 4,
                               "uncompressed size " + std::to_string(unpacked) +
                                   " != POINTS*record = " + std::to_string(n) + " x " +
                                   std::to_string(h.record_size));
  }
  if (packed > file - off - 8) {
    return internal::ByteError(path, off,
                               "truncated: compressed size " + std::to_string(packed) + " but " +
                                   std::to_string(file - off - 8) + " bytes follow");
  }
  // LZF expands at most ~100x (a 3-byte back reference yields 264 bytes): a larger
  // claim is corrupt, and refusing it avoids allocating for it.
  if (unpacked > packed * 100 + 64) {
    return internal::ByteError(path, off + 4,
                               "uncompressed size " + std::to_string(unpacked) +
                                   " impossible from " + std::to_string(packed) + " LZF bytes");
  }
  std::vector<char> raw(static_cast<size_t>(unpacked));
  const unsigned got = lzf_decompress(data.data() + off + 8, static_cast<unsigned>(packed),
                                      raw.data(), static_cast<unsigned>(unpacked));
  if (static_cast<int64_t>(got) != unpacked) {
    return internal::ByteError(path, off + 8,
                               "corrupt LZF data (decompressed " + std::to_string(got) + " of " +
                                   std::to_string(unpacked) + " bytes)");
  }
  // Struct of arrays: field f's n values start at n * (its offset in a record).
  points->resize(static_cast<size_t>(n));
  const PcdField* f[3] = {&h.fields[h.xyz[0]], &h.fields[h.xyz[1]], &h.fields[h.xyz[2]]};
  const char* base[3];
  for (int a = 0; a < 3; ++a) base[a] = raw.data() + n * f[a]->offset;
  for (int64_t i = 0; i < n; ++i) {
    (*points)[i] = Eigen::Vector3f(LoadCoord(base[0] + i * f[0]->size, f[0]->size),
                                   LoadCoord(base[1] + i * f[1]->size, f[1]->size),
                                   LoadCoord(base[2] + i * f[2]->size, f[2]->size));
  }
  if (h.ring >= 0) {
    const PcdField& r = h.fields[h.ring];
    const char* ring_base = raw.data() + n * r.offset;
    rings->resize(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) (*rings)[i] = LoadInteger(ring_base + i * r.size, r);
  }
  return Status::Ok();
}

}  // namespace

Result<Scan> ReadPcd(const std::string& path, std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::string data, internal::ReadWholeFile(path));
  return ParsePcd(data, path, cell_of_file_point);
}

Result<Scan> ParsePcd(std::string_view data, const std::string& path,
                      std::vector<int>* cell_of_file_point) {
  SILHOUETTE_ASSIGN_OR_RETURN(PcdHeader h, ParseHeader(path, data));
  std::vector<Eigen::Vector3f> points;
  std::vector<int64_t> ring_ids;
  switch (h.data) {
    case PcdData::kAscii:
      SILHOUETTE_RETURN_IF_ERROR(ReadAscii(path, data, h, &points, &ring_ids));
      break;
    case PcdData::kBinary:
      SILHOUETTE_RETURN_IF_ERROR(ReadBinary(path, data, h, &points, &ring_ids));
      break;
    case PcdData::kCompressed:
      SILHOUETTE_RETURN_IF_ERROR(ReadCompressed(path, data, h, &points, &ring_ids));
      break;
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Scan scan;
  if (h.height > 1) {
    scan.width = static_cast<int>(h.width);
    scan.height = static_cast<int>(h.height);
    scan.valid.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      scan.valid[i] = points[i].allFinite() ? 1 : 0;
      if (!scan.valid[i]) points[i] = Eigen::Vector3f::Constant(nan);
    }
    scan.points = std::move(points);
    const bool flipped = OrientRowsUpward(scan);
    if (cell_of_file_point) *cell_of_file_point = StoredGridCells(scan.width, scan.height, flipped);
  } else if (h.ring >= 0) {
    SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<int> rings,
                                internal::CheckRingIds(ring_ids, path));
    SILHOUETTE_ASSIGN_OR_RETURN(scan,
                                internal::OrganizeList(points, &rings, path, cell_of_file_point));
  } else {
    SILHOUETTE_ASSIGN_OR_RETURN(scan,
                                internal::OrganizeList(points, nullptr, path, cell_of_file_point));
  }
  scan.pose = h.viewpoint;
  return scan;
}

}  // namespace silhouette
