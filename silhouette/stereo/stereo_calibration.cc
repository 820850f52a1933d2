#include "silhouette/stereo/stereo_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace silhouette {
namespace {

// Rectified cameras share the focal length and, after stereoRectify's
// CALIB_ZERO_DISPARITY (its default, and what ROS's camera_calibration uses), the
// principal point; values written to text with ~16 digits agree far better than this.
constexpr double kRelativeTolerance = 1e-6;

std::string Number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Status FieldError(const std::string& field, const std::string& rule) {
  return Status::InvalidArgument(field + ": " + rule);
}

bool SameValue(double a, double b, double scale) {
  return std::abs(a - b) <= kRelativeTolerance * std::max(1.0, std::abs(scale));
}

// FileStorage guesses the format from the text: XML and JSON by their first character,
// YAML only by the "%YAML" directive, which ROS's camera_calibration does not write.
std::string WithYamlDirective(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return text;
  if (text.compare(first, 5, "%YAML") == 0 || text[first] == '<' || text[first] == '{') {
    return text;
  }
  return "%YAML:1.0\n" + text;
}

// CameraInfo message dumps (rostopic echo, ros2 topic echo) differ from what
// FileStorage reads in two ways: "---" ends each message, and ROS 2 writes a list as
// "- x" lines at its key's indentation. Keeps the first message and indents those items
// (camera_calibration's files have neither, and pass unchanged).
std::string FirstRosMessage(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  bool content = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("---", 0) == 0 && line.find_first_not_of(' ', 3) == std::string::npos) {
      if (content) break;
      continue;
    }
    if (line.rfind("- ", 0) == 0 || line == "-") out += "  ";
    if (line.find_first_not_of(' ') != std::string::npos && line[0] != '%' && line[0] != '#') {
      content = true;
    }
    out += line;
    out += '\n';
  }
  return out;
}

// Opens `text` (YAML, XML or JSON) into `fs`; `what` names it in errors.
Status Open(const std::string& text, const std::string& what, cv::FileStorage* fs) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    return FieldError(what, "empty text");
  }
  try {
    fs->open(WithYamlDirective(text), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    return FieldError(what, std::string("not parseable as YAML, XML or JSON: ") + e.err);
  }
  if (!fs->isOpened()) return FieldError(what, "not parseable as YAML, XML or JSON");
  return Status::Ok();
}

// The numbers of a sequence node, in order; InvalidArgument at the first non-number.
Result<std::vector<double>> Numbers(const cv::FileNode& seq, const std::string& field) {
  if (!seq.isSeq()) return FieldError(field, "must be a list of numbers");
  std::vector<double> out;
  out.reserve(seq.size());
  for (cv::FileNodeIterator it = seq.begin(); it != seq.end(); ++it) {
    const cv::FileNode n = *it;
    if (!n.isInt() && !n.isReal()) {
      return FieldError(field, "element " + std::to_string(out.size()) + " is not a number");
    }
    out.push_back(static_cast<double>(n));
  }
  return out;
}

// `node` as a rows x cols matrix, row-major: an OpenCV matrix
// (!!opencv-matrix, or XML type_id="opencv-matrix"), ROS's {rows, cols, data} map, or a
// plain list of rows * cols numbers (ROS message dumps: "P: [...]"). `field` names it in
// errors. Every element must be finite.
Result<cv::Mat1d> ReadMatrix(const cv::FileNode& node, const std::string& field, int rows,
                             int cols) {
  if (node.empty()) return FieldError(field, "missing");
  std::vector<double> values;
  int got_rows = 0, got_cols = 0;
  if (node.isMap() && !node["dt"].empty()) {
    cv::Mat m;
    try {
      node >> m;
    } catch (const cv::Exception& e) {
      return FieldError(field, std::string("not a readable OpenCV matrix: ") + e.err);
    }
    if (m.empty() || m.channels() != 1) return FieldError(field, "not a one-channel matrix");
    cv::Mat1d d;
    m.convertTo(d, CV_64F);
    got_rows = d.rows;
    got_cols = d.cols;
    values.assign(d.begin(), d.end());
  } else if (node.isMap()) {
    const cv::FileNode r = node["rows"], c = node["cols"];
    if (!r.isInt() || !c.isInt()) return FieldError(field, "needs integer rows and cols");
    got_rows = static_cast<int>(r);
    got_cols = static_cast<int>(c);
    SILHOUETTE_ASSIGN_OR_RETURN(values, Numbers(node["data"], field + ".data"));
    if (static_cast<int64_t>(values.size()) != int64_t{got_rows} * got_cols) {
      return FieldError(field + ".data", "has " + std::to_string(values.size()) + " numbers for " +
                                             std::to_string(got_rows) + "x" +
                                             std::to_string(got_cols));
    }
  } else {
    SILHOUETTE_ASSIGN_OR_RETURN(values, Numbers(node, field));
    if (static_cast<int>(values.size()) != rows * cols) {
      return FieldError(field, "must be " + std::to_string(rows * cols) + " numbers (" +
                                   std::to_string(rows) + "x" + std::to_string(cols) + "), got " +
                                   std::to_string(values.size()));
    }
    got_rows = rows;
    got_cols = cols;
  }
  // A vector may be written as a row or a column (T is 3x1 from stereoCalibrate).
  const bool vector_either_way = (rows == 1 || cols == 1) && (got_rows == 1 || got_cols == 1) &&
                                 got_rows * got_cols == rows * cols;
  if (!(got_rows == rows && got_cols == cols) && !vector_either_way) {
    return FieldError(field, "must be " + std::to_string(rows) + "x" + std::to_string(cols) +
                                 ", got " + std::to_string(got_rows) + "x" +
                                 std::to_string(got_cols));
  }
  cv::Mat1d out(rows, cols);
  for (int i = 0; i < rows * cols; ++i) {
    if (!std::isfinite(values[i])) {
      return FieldError(field, "element " + std::to_string(i) + " is not finite");
    }
    out(i / cols, i % cols) = values[i];
  }
  return out;
}

// The optional image size under `width_key` / `height_key` (both or neither); 0 x 0
// when absent. `prefix` names the file in errors.
Status ReadOptionalImageSize(const cv::FileStorage& fs, const char* width_key,
                             const char* height_key, const std::string& prefix, int* width,
                             int* height) {
  const cv::FileNode w = fs[width_key], h = fs[height_key];
  *width = *height = 0;
  if (w.empty() && h.empty()) return Status::Ok();
  const std::string wf = prefix + "." + width_key, hf = prefix + "." + height_key;
  if (w.empty()) return FieldError(wf, std::string("missing while ") + height_key + " is set");
  if (h.empty()) return FieldError(hf, std::string("missing while ") + width_key + " is set");
  if (!w.isInt() || static_cast<int>(w) <= 0) return FieldError(wf, "must be a positive integer");
  if (!h.isInt() || static_cast<int>(h) <= 0) return FieldError(hf, "must be a positive integer");
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  return Status::Ok();
}

// The first of `names` present in `fs`, or an empty node (with `used` = names[0]).
cv::FileNode FirstOf(const cv::FileStorage& fs, std::initializer_list<const char*> names,
                     std::string* used) {
  for (const char* n : names) {
    const cv::FileNode node = fs[n];
    if (!node.empty()) {
      *used = n;
      return node;
    }
  }
  *used = *names.begin();
  return cv::FileNode();
}

// fx, fy, cx, cy and the baseline from the left and right rectified 3x4 projections
// P = [f 0 cx Tx; 0 f cy Ty; 0 0 1 0] with Tx = -f B for the right camera. `left_name`,
// `right_name` name the matrices in errors.
Result<StereoCalibration> FromProjections(const cv::Mat1d& pl, const cv::Mat1d& pr,
                                          const std::string& left_name,
                                          const std::string& right_name) {
  StereoCalibration c;
  c.fx = pl(0, 0);
  c.fy = pl(1, 1);
  c.cx = pl(0, 2);
  c.cy = pl(1, 2);
  if (!(c.fx > 0)) return FieldError(left_name + "(0,0)", "fx must be positive");
  if (!SameValue(pr(0, 0), c.fx, c.fx) || !SameValue(pr(1, 1), c.fy, c.fy)) {
    return FieldError(right_name, "focal length " + Number(pr(0, 0)) + " differs from " +
                                      left_name + "'s " + Number(c.fx) + " (not a rectified pair)");
  }
  if (!SameValue(pr(0, 2), c.cx, c.fx) || !SameValue(pr(1, 2), c.cy, c.fx)) {
    return FieldError(right_name, "principal point (" + Number(pr(0, 2)) + ", " + Number(pr(1, 2)) +
                                      ") differs from " + left_name +
                                      "'s; rectify with zero disparity at infinity "
                                      "(stereoRectify's CALIB_ZERO_DISPARITY)");
  }
  if (!SameValue(pr(1, 3), pl(1, 3), c.fx)) {
    return FieldError(right_name + "(1,3)",
                      "non-zero: a vertical rig, only horizontal rigs are supported");
  }
  c.baseline_m = -(pr(0, 3) - pl(0, 3)) / c.fx;
  if (!(c.baseline_m > 0)) {
    return FieldError(right_name + "(0,3)", "Tx = " + Number(pr(0, 3)) +
                                                " must be negative (-fx * baseline): the "
                                                "right camera must be right of the left");
  }
  return c;
}

}  // namespace

Status StereoCalibration::Validate() const {
  if (!(std::isfinite(fx) && fx > 0)) return FieldError("calibration.fx", "must be positive");
  if (!(std::isfinite(fy) && fy > 0)) return FieldError("calibration.fy", "must be positive");
  if (!std::isfinite(cx)) return FieldError("calibration.cx", "must be finite");
  if (!std::isfinite(cy)) return FieldError("calibration.cy", "must be finite");
  if (!(std::isfinite(baseline_m) && baseline_m > 0)) {
    return FieldError("calibration.baseline_m", "must be positive");
  }
  if (width < 0) return FieldError("calibration.width", "must be >= 0");
  if (height < 0) return FieldError("calibration.height", "must be >= 0");
  if ((width == 0) != (height == 0)) {
    return FieldError("calibration.width", "width and height must both be set or both be 0");
  }
  return Status::Ok();
}

Status StereoCalibration::CheckImageSize(const cv::Size& size) const {
  if (width == 0 && height == 0) return Status::Ok();
  if (size.width != width || size.height != height) {
    return Status::InvalidArgument(
        "image size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
        " differs from the calibration's " + std::to_string(width) + "x" + std::to_string(height));
  }
  return Status::Ok();
}

Result<Eigen::Vector3d> StereoCalibration::Triangulate(const cv::Point2d& left,
                                                       const cv::Point2d& right) const {
  SILHOUETTE_RETURN_IF_ERROR(Validate());
  if (!std::isfinite(left.x) || !std::isfinite(left.y) || !std::isfinite(right.x) ||
      !std::isfinite(right.y)) {
    return Status::InvalidArgument("triangulate: image point not finite");
  }
  const double disparity = left.x - right.x;
  if (!(disparity > 0)) {
    return Status::InvalidArgument("triangulate: disparity " + Number(disparity) +
                                   " px must be positive (left.x > right.x)");
  }
  const double z = fx * baseline_m / disparity;
  // Both rows observe the same epipolar line; their mean is the better estimate when
  // rectification leaves a residual, and either one when it does not.
  const double v = 0.5 * (left.y + right.y);
  return Eigen::Vector3d((left.x - cx) * z / fx, (v - cy) * z / fy, z);
}

Result<StereoCalibration> ParseOpenCvStereoCalibration(const std::string& text) {
  cv::FileStorage fs;
  SILHOUETTE_RETURN_IF_ERROR(Open(text, "calibration", &fs));
  const bool has_p1 = !fs["P1"].empty(), has_p2 = !fs["P2"].empty();
  StereoCalibration c;
  if (has_p1 || has_p2) {
    SILHOUETTE_ASSIGN_OR_RETURN(const cv::Mat1d p1, ReadMatrix(fs["P1"], "calibration.P1", 3, 4));
    SILHOUETTE_ASSIGN_OR_RETURN(const cv::Mat1d p2, ReadMatrix(fs["P2"], "calibration.P2", 3, 4));
    SILHOUETTE_ASSIGN_OR_RETURN(c, FromProjections(p1, p2, "calibration.P1", "calibration.P2"));
  } else if (!fs["M1"].empty() || !fs["T"].empty()) {
    if (fs["T"].empty()) {
      return FieldError("calibration.T",
                        "missing: M1 alone is the intrinsics; pass the "
                        "extrinsics (P1 and P2) or a file with M1 and T");
    }
    SILHOUETTE_ASSIGN_OR_RETURN(const cv::Mat1d m1, ReadMatrix(fs["M1"], "calibration.M1", 3, 3));
    SILHOUETTE_ASSIGN_OR_RETURN(const cv::Mat1d t, ReadMatrix(fs["T"], "calibration.T", 3, 1));
    c.fx = m1(0, 0);
    c.fy = m1(1, 1);
    c.cx = m1(0, 2);
    c.cy = m1(1, 2);
    c.baseline_m = cv::norm(t);
  } else {
    return FieldError("calibration",
                      "needs P1 and P2 (rectified, from stereoRectify) or M1 and T (from "
                      "stereoCalibrate); found neither");
  }
  SILHOUETTE_RETURN_IF_ERROR(
      ReadOptionalImageSize(fs, "image_width", "image_height", "calibration", &c.width, &c.height));
  SILHOUETTE_RETURN_IF_ERROR(c.Validate());
  return c;
}

Result<StereoCalibration> ParseRosCameraInfoPair(const std::string& left_yaml,
                                                 const std::string& right_yaml) {
  const std::string names[2] = {"left", "right"};
  cv::Mat1d p[2];
  std::string p_field[2];
  int width[2] = {0, 0}, height[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    cv::FileStorage fs;
    SILHOUETTE_RETURN_IF_ERROR(
        Open(FirstRosMessage(i == 0 ? left_yaml : right_yaml), names[i], &fs));
    std::string key;
    // camera_calibration's file, else a CameraInfo message dump (ROS 1 "P", ROS 2 "p").
    const cv::FileNode pn = FirstOf(fs, {"projection_matrix", "P", "p"}, &key);
    p_field[i] = names[i] + "." + key;
    SILHOUETTE_ASSIGN_OR_RETURN(p[i], ReadMatrix(pn, p_field[i], 3, 4));
    if (!fs["image_width"].empty() || !fs["image_height"].empty()) {
      SILHOUETTE_RETURN_IF_ERROR(ReadOptionalImageSize(fs, "image_width", "image_height", names[i],
                                                       &width[i], &height[i]));
    } else {
      SILHOUETTE_RETURN_IF_ERROR(
          ReadOptionalImageSize(fs, "width", "height", names[i], &width[i], &height[i]));
    }
  }
  if (width[0] != width[1] || height[0] != height[1]) {
    return FieldError("right.image_width", "image size " + std::to_string(width[1]) + "x" +
                                               std::to_string(height[1]) + " differs from left's " +
                                               std::to_string(width[0]) + "x" +
                                               std::to_string(height[0]));
  }
  SILHOUETTE_ASSIGN_OR_RETURN(StereoCalibration c,
                              FromProjections(p[0], p[1], p_field[0], p_field[1]));
  c.width = width[0];
  c.height = height[0];
  SILHOUETTE_RETURN_IF_ERROR(c.Validate());
  return c;
}

}  // namespace silhouette
