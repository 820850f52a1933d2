// Helpers shared by the scan readers and writers: whole-file reading with a size cap,
// error messages that name the file and the line or byte offset, and allocation-free
// tokenising and number parsing. Internal: not part of the scan_reader.h contract.
#pragma once

#include <Eigen/Core>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette::internal {

// Larger files are refused before reading: a scan of a few million points is < 200 MB
// even as text, and refusing early protects the server's memory.
inline constexpr int64_t kMaxScanFileBytes = int64_t{1} << 30;

// "<path>: line <n>: <what>"; InvalidArgument for malformed text.
inline Status LineError(const std::string& path, int64_t line, const std::string& what) {
  return Status::InvalidArgument(path + ": line " + std::to_string(line) + ": " + what);
}

// "<path>: byte <offset>: <what>"; DataLoss, for binary data that ends early or is corrupt.
inline Status ByteError(const std::string& path, int64_t offset, const std::string& what) {
  return Status::DataLoss(path + ": byte " + std::to_string(offset) + ": " + what);
}

inline Result<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::NotFound(path + ": cannot open file");
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::DataLoss(path + ": cannot determine file size");
  if (size > kMaxScanFileBytes) {
    return Status::ResourceExhausted(path + ": file of " + std::to_string(size) +
                                     " bytes exceeds the " + std::to_string(kMaxScanFileBytes) +
                                     "-byte limit");
  }
  std::string data(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(data.data(), size)) {
    return Status::DataLoss(path + ": read failed");
  }
  return data;
}

// Walks a text buffer line by line (LF or CRLF), counting lines from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text, size_t start = 0) : text_(text), pos_(start) {}

  // False at the end of the buffer.
  bool Next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos_ = end + 1;
    ++line_number_;
    *line = l;
    return true;
  }
  int64_t line_number() const { return line_number_; }
  // Byte offset of the first character after the last line returned.
  size_t position() const { return pos_ < text_.size() ? pos_ : text_.size(); }

 private:
  std::string_view text_;
  size_t pos_;
  int64_t line_number_ = 0;
};

inline bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits on blanks into at most `max_tokens` views; returns the number of tokens found,
// which may exceed max_tokens (the excess is counted, not stored).
inline int SplitTokens(std::string_view line, std::string_view* tokens, int max_tokens) {
  int n = 0;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && !IsSpace(line[j])) ++j;
    if (n < max_tokens) tokens[n] = line.substr(i, j - i);
    ++n;
    i = j;
  }
  return n;
}

// Whole-token parse; accepts a leading '+', "nan" and "inf" (PCL writes "nan").
inline bool ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  if (ec == std::errc::result_out_of_range) {
    // Overflow or denormal underflow: keep parsing as +/-inf or 0, the point then
    // fails the validity checks instead of failing the whole file.
    *value = std::strtod(std::string(token).c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == end;
}

inline bool ParseInt64(std::string_view token, int64_t* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

// Quotes a token for an error message, cut to a readable length.
inline std::string Quote(std::string_view token) {
  constexpr size_t kMax = 40;
  std::string s(token.substr(0, kMax));
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  }
  return "'" + s + (token.size() > kMax ? "...'" : "'");
}

// Little-endian load of a trivially copyable value (all supported hosts are LE).
template <typename T>
inline T LoadLE(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// An unorganized point list as a Scan: by RingOrganizer when `rings` (one beam id per
// point, range-checked by CheckRingIds) is not null, else by ScanOrganizer. Errors are
// prefixed with `path`. Defined in scan_reader.cc.
Result<Scan> OrganizeList(const std::vector<Eigen::Vector3f>& points, const std::vector<int>* rings,
                          const std::string& path, std::vector<int>* cell_of_point = nullptr);

// Beam ids as read (any integer type) to RingOrganizer's ints: InvalidArgument naming
// the file, the point and the value when one is outside [0, RingOrganizer::kMaxRingId].
Result<std::vector<int>> CheckRingIds(const std::vector<int64_t>& ids, const std::string& path);

// 3DTK's frame (left-handed: x right, y up, z forward, centimetres) to REP-103 metres
// and back. Defined in threedtk_reader.cc.
Eigen::Vector3f PointFrom3dtk(double x_cm, double y_cm, double z_cm);
Eigen::Vector3d PointTo3dtk(const Eigen::Vector3f& p_m);
// A 3DTK pose (position in cm, Euler angles rx ry rz in degrees, world_from_scanner =
// Rx * Ry * Rz then translation, all in 3DTK's frame) as a REP-103 Pose, and back.
Pose PoseFrom3dtk(const Eigen::Vector3d& position_cm, const Eigen::Vector3d& euler_deg);
void PoseTo3dtk(const Pose& pose, Eigen::Vector3d* position_cm, Eigen::Vector3d* euler_deg);

}  // namespace silhouette::internal
