#include "proto/stereo_convert.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace silhouette {
namespace {

Status Bad(const std::string& field, const std::string& what) {
  return Status::InvalidArgument(field + ": " + what);
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

uint32_t BigEndian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<uint8_t>(b[at + i]);
  return v;
}

bool IsPng(const std::string& b) {
  static const char kSignature[] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSignature, 8) == 0;
}

bool IsJpeg(const std::string& b) {
  return b.size() >= 3 && static_cast<uint8_t>(b[0]) == 0xFF &&
         static_cast<uint8_t>(b[1]) == 0xD8 && static_cast<uint8_t>(b[2]) == 0xFF;
}

// The frame header (SOFn: C0-C3, C5-C7, C9-CB, CD-CF) among the JPEG markers before
// the first scan; every other segment is skipped by its length.
Result<cv::Size> JpegSize(const std::string& b, const std::string& field) {
  size_t i = 2;
  while (i + 1 < b.size()) {
    if (static_cast<uint8_t>(b[i]) != 0xFF)
      return Bad(field, "JPEG marker expected at byte " + std::to_string(i));
    uint8_t marker = static_cast<uint8_t>(b[i + 1]);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    i += 2;
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) break;  // end of image or first scan: no frame
    if (i + 2 > b.size()) break;
    const uint32_t length = BigEndian(b, i, 2);
    if (length < 2) return Bad(field, "JPEG segment length " + std::to_string(length));
    const bool frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (i + 7 > b.size()) break;
      return cv::Size(static_cast<int>(BigEndian(b, i + 5, 2)),
                      static_cast<int>(BigEndian(b, i + 3, 2)));
    }
    i += length;
  }
  return Bad(field, "JPEG without a frame header (truncated?)");
}

int ChannelsOf(const std::string& encoding) {
  if (encoding == "bgr8" || encoding == "rgb8") return 3;
  if (encoding == "mono8") return 1;
  return 0;
}

Result<cv::Mat> RawImageFromProto(const v1::RawImage& raw, const ConvertLimits& limits,
                                  const std::string& field) {
  if (raw.width() == 0) return Bad(field + ".width", "must be positive");
  if (raw.height() == 0) return Bad(field + ".height", "must be positive");
  const int64_t pixels = static_cast<int64_t>(raw.width()) * raw.height();
  if (pixels > limits.max_image_pixels) {
    return Bad(field, SizeText(raw.width(), raw.height()) + " = " + std::to_string(pixels) +
                          " pixels exceeds the limit of " +
                          std::to_string(limits.max_image_pixels));
  }
  const int channels = ChannelsOf(raw.encoding());
  if (channels == 0) {
    return Bad(field + ".encoding", "'" + raw.encoding() + "' is not bgr8, rgb8 or mono8");
  }
  const uint64_t row_bytes = static_cast<uint64_t>(raw.width()) * channels;
  const uint64_t step = raw.step() == 0 ? row_bytes : raw.step();
  if (step < row_bytes) {
    return Bad(field + ".step", std::to_string(step) + " is less than width * channels = " +
                                    std::to_string(row_bytes));
  }
  const uint64_t expected = step * raw.height();
  if (raw.data().size() != expected) {
    return Bad(field + ".data",
               std::to_string(raw.data().size()) + " bytes, expected " + std::to_string(expected));
  }
  const cv::Mat view(static_cast<int>(raw.height()), static_cast<int>(raw.width()),
                     CV_8UC(channels), const_cast<char*>(raw.data().data()),
                     static_cast<size_t>(step));
  cv::Mat bgr;
  if (raw.encoding() == "bgr8") {
    bgr = view.clone();
  } else if (raw.encoding() == "rgb8") {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  } else {
    cv::cvtColor(view, bgr, cv::COLOR_GRAY2BGR);
  }
  return bgr;
}

Result<cv::Mat> EncodedImageFromProto(const std::string& bytes, const ConvertLimits& limits,
                                      const std::string& field) {
  SILHOUETTE_ASSIGN_OR_RETURN(cv::Size size, EncodedImageSize(bytes, field));
  if (size.width <= 0 || size.height <= 0) {
    return Bad(field, "the header declares a " + SizeText(size.width, size.height) + " image");
  }
  const int64_t pixels = static_cast<int64_t>(size.width) * size.height;
  if (pixels > limits.max_image_pixels) {
    return Bad(field, SizeText(size.width, size.height) + " = " + std::to_string(pixels) +
                          " pixels exceeds the limit of " +
                          std::to_string(limits.max_image_pixels));
  }
  cv::Mat decoded;
  try {
    const cv::Mat data(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    decoded = cv::imdecode(data, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    return Bad(field, std::string("could not be decoded: ") + e.what());
  }
  if (decoded.empty()) return Bad(field, "could not be decoded (corrupt or truncated)");
  if (decoded.size() != size) {
    return Bad(field, "decoded to " + SizeText(decoded.cols, decoded.rows) +
                          " but the header says " + SizeText(size.width, size.height));
  }
  return decoded;
}

// "calibration.fx: ..." (StereoCalibration::Validate) as "<field>.fx: ...": the wire's
// values carry the same names.
Status RenameCalibrationField(const Status& s, const std::string& field) {
  const std::string prefix = "calibration.";
  if (s.ok() || s.message().rfind(prefix, 0) != 0) return s.WithPrefix(field);
  return Status(s.code(), field + "." + s.message().substr(prefix.size()));
}

Result<int> ImageDimension(uint32_t value, const std::string& field) {
  if (value > static_cast<uint32_t>(std::numeric_limits<int>::max())) {
    return Bad(field, std::to_string(value) + " is too large");
  }
  return static_cast<int>(value);
}

}  // namespace

Result<cv::Size> EncodedImageSize(const std::string& bytes, const std::string& field) {
  if (bytes.empty()) return Bad(field, "empty");
  if (IsPng(bytes)) {
    if (bytes.size() < 24 || bytes.compare(12, 4, "IHDR") != 0) {
      return Bad(field, "PNG without an IHDR header (truncated?)");
    }
    const uint32_t w = BigEndian(bytes, 16, 4), h = BigEndian(bytes, 20, 4);
    if (w > (1u << 30) || h > (1u << 30)) {
      return Bad(field, "the PNG header declares " + SizeText(w, h));
    }
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
  }
  if (IsJpeg(bytes)) return JpegSize(bytes, field);
  return Bad(field, "neither PNG nor JPEG data");
}

Result<cv::Mat> ColorImageFromProto(const v1::ColorImage& image, const ConvertLimits& limits,
                                    const std::string& field) {
  switch (image.content_case()) {
    case v1::ColorImage::kEncoded:
      return EncodedImageFromProto(image.encoded(), limits, field + ".encoded");
    case v1::ColorImage::kRaw:
      return RawImageFromProto(image.raw(), limits, field + ".raw");
    default:
      return Bad(field, "missing (set encoded or raw)");
  }
}

void ColorImageToProto(const cv::Mat& image, v1::ColorImage* out) {
  std::vector<uchar> png;
  cv::imencode(".png", image, png);
  out->set_encoded(std::string(png.begin(), png.end()));
}

Result<StereoCalibration> StereoCalibrationFromProto(const v1::StereoCalibrationSource& source,
                                                     const ConvertLimits& limits,
                                                     const std::string& field) {
  auto check_length = [&](const std::string& text, const std::string& name) {
    if (static_cast<int64_t>(text.size()) > limits.max_calibration_bytes) {
      return Bad(name, std::to_string(text.size()) + " bytes, at most " +
                           std::to_string(limits.max_calibration_bytes));
    }
    return Status::Ok();
  };
  switch (source.source_case()) {
    case v1::StereoCalibrationSource::kValues: {
      const v1::StereoCalibration& v = source.values();
      const std::string name = field + ".values";
      StereoCalibration c;
      c.fx = v.fx();
      c.fy = v.fy();
      c.cx = v.cx();
      c.cy = v.cy();
      c.baseline_m = v.baseline_m();
      SILHOUETTE_ASSIGN_OR_RETURN(c.width, ImageDimension(v.width(), name + ".width"));
      SILHOUETTE_ASSIGN_OR_RETURN(c.height, ImageDimension(v.height(), name + ".height"));
      SILHOUETTE_RETURN_IF_ERROR(RenameCalibrationField(c.Validate(), name));
      return c;
    }
    case v1::StereoCalibrationSource::kOpencvYaml: {
      const std::string name = field + ".opencv_yaml";
      SILHOUETTE_RETURN_IF_ERROR(check_length(source.opencv_yaml(), name));
      Result<StereoCalibration> c = ParseOpenCvStereoCalibration(source.opencv_yaml());
      if (!c.ok()) return c.status().WithPrefix(name);
      return c;
    }
    case v1::StereoCalibrationSource::kRosCameraInfo: {
      const std::string name = field + ".ros_camera_info";
      const v1::RosCameraInfoPair& ros = source.ros_camera_info();
      SILHOUETTE_RETURN_IF_ERROR(check_length(ros.left_yaml(), name + ".left_yaml"));
      SILHOUETTE_RETURN_IF_ERROR(check_length(ros.right_yaml(), name + ".right_yaml"));
      Result<StereoCalibration> c = ParseRosCameraInfoPair(ros.left_yaml(), ros.right_yaml());
      if (!c.ok()) return c.status().WithPrefix(name);
      return c;
    }
    default:
      return Bad(field, "missing (set values, opencv_yaml or ros_camera_info)");
  }
}

Result<StereoPair> StereoPairFromProto(const v1::StereoPair& pair, const ConvertLimits& limits,
                                       const std::string& field) {
  StereoPair out;
  SILHOUETTE_ASSIGN_OR_RETURN(out.left, ColorImageFromProto(pair.left(), limits, field + ".left"));
  SILHOUETTE_ASSIGN_OR_RETURN(out.right,
                              ColorImageFromProto(pair.right(), limits, field + ".right"));
  if (out.left.size() != out.right.size()) {
    return Bad(field + ".right", SizeText(out.right.cols, out.right.rows) + ", left is " +
                                     SizeText(out.left.cols, out.left.rows) +
                                     " (a rectified pair has one size)");
  }
  if (!pair.has_calibration()) return Bad(field + ".calibration", "missing");
  SILHOUETTE_ASSIGN_OR_RETURN(
      out.calibration,
      StereoCalibrationFromProto(pair.calibration(), limits, field + ".calibration"));
  SILHOUETTE_RETURN_IF_ERROR(
      out.calibration.CheckImageSize(out.left.size()).WithPrefix(field + ".calibration"));
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(out).WithPrefix(field));
  return out;
}

Result<StereoExampleFromWire> StereoExampleFromProto(const v1::StereoExample& example,
                                                     const ConvertLimits& limits,
                                                     const std::string& field) {
  StereoExampleFromWire out;
  if (!example.has_pair()) return Bad(field + ".pair", "missing");
  SILHOUETTE_ASSIGN_OR_RETURN(out.pair,
                              StereoPairFromProto(example.pair(), limits, field + ".pair"));
  switch (example.marking_case()) {
    case v1::StereoExample::kMask: {
      if (example.mask().has_png()) {  // the size first: a small PNG can claim gigapixels
        SILHOUETTE_ASSIGN_OR_RETURN(cv::Size declared,
                                    EncodedImageSize(example.mask().png(), field + ".mask.png"));
        if (declared != out.pair.left.size()) {
          return Bad(field + ".mask", SizeText(declared.width, declared.height) +
                                          ", the left image is " +
                                          SizeText(out.pair.left.cols, out.pair.left.rows));
        }
      }
      SILHOUETTE_ASSIGN_OR_RETURN(cv::Mat1b mask,
                                  GrayImageFromProto(example.mask(), field + ".mask"));
      if (mask.size() != out.pair.left.size()) {
        return Bad(field + ".mask", SizeText(mask.cols, mask.rows) + ", the left image is " +
                                        SizeText(out.pair.left.cols, out.pair.left.rows));
      }
      if (cv::countNonZero(mask) == 0) return Bad(field + ".mask", "marks no pixel");
      out.mask = mask;
      break;
    }
    case v1::StereoExample::kBbox: {
      const v1::BoundingBox2D& b = example.bbox();
      out.box = cv::Rect(b.x(), b.y(), b.width(), b.height());
      break;
    }
    default:
      break;  // unmarked: the clusterer's rule (what does not touch the border)
  }
  return out;
}

Result<std::optional<StereoRule>> StereoRuleFromProto(v1::StereoRule rule,
                                                      const std::string& field) {
  switch (rule) {
    case v1::STEREO_RULE_DEFAULT:
      return std::optional<StereoRule>();
    case v1::STEREO_RULE_THESIS:
      return std::optional<StereoRule>(StereoRule::kThesis);
    case v1::STEREO_RULE_FUSED:
      return std::optional<StereoRule>(StereoRule::kFused);
    default:
      return Bad(field, "unknown stereo rule " + std::to_string(static_cast<int>(rule)));
  }
}

void StereoRecognitionToProto(const StereoRecognition& recognition,
                              const std::vector<StereoClassModel>& models, bool include_mask,
                              v1::RecognizeStereoResponse* out) {
  auto model_of = [&](const StereoCandidate& c) -> const StereoClassModel* {
    return c.model >= 0 && c.model < static_cast<int>(models.size()) ? &models[c.model] : nullptr;
  };
  for (const StereoCandidate& c : recognition.candidates) {
    v1::StereoCandidate* p = out->add_candidates();
    if (const StereoClassModel* m = model_of(c)) {
      p->set_class_name(m->class_name);
      p->set_train_scale_m(m->train_scale_m);
      p->set_train_silhouette_scale_m(m->train_silhouette_scale_m);
      p->set_train_region_silhouette_scale_m(m->train_region_silhouette_scale_m);
    }
    p->set_silhouette_scale_m(c.silhouette_scale_m);
    p->set_silhouette_error_p(c.silhouette_error_p);
    p->set_score(c.score);
    p->set_error_p(c.error_p);
    p->set_colour_similarity(c.colour_similarity);
    p->set_shape_similarity(c.shape_similarity);
    p->set_scale_m(c.scale_m);
    p->set_accepted(c.accepted);
    p->set_measured(c.measured);
    p->set_why_not(c.why_not);
    p->set_background_cut(c.background_cut);
    p->set_relief_step_fraction(c.relief_step_fraction);
    p->set_flat(c.flat);
  }
  if (recognition.answer >= 0 &&
      recognition.answer < static_cast<int>(recognition.candidates.size())) {
    if (const StereoClassModel* m = model_of(recognition.candidates[recognition.answer])) {
      out->set_class_name(m->class_name);
    }
  }
  if (recognition.measurement) {
    const StereoMeasurement& m = *recognition.measurement;
    out->set_scale_m(m.thesis_status.ok() ? m.scale.scale_m : 0);
    out->set_silhouette_scale_m(m.silhouette.scale_m);
    for (const StereoMatch& match : m.matches) {
      v1::CurveFeatureMatch* p = out->add_matches();
      const cv::Point2d& l = m.left_features[match.left].point;
      const cv::Point2d& r = m.right_features[match.right].point;
      p->mutable_left()->set_x(cvRound(l.x));
      p->mutable_left()->set_y(cvRound(l.y));
      p->mutable_right()->set_x(cvRound(r.x));
      p->mutable_right()->set_y(cvRound(r.y));
      p->mutable_point()->set_x(match.point.x());
      p->mutable_point()->set_y(match.point.y());
      p->mutable_point()->set_z(match.point.z());
    }
    const cv::Rect& box = m.left.box;
    out->mutable_bbox()->set_x(box.x);
    out->mutable_bbox()->set_y(box.y);
    out->mutable_bbox()->set_width(box.width);
    out->mutable_bbox()->set_height(box.height);
    if (include_mask && !m.left.mask.empty()) GrayImageToProto(m.left.mask, out->mutable_mask());
  }
  for (const auto& [stage, ms] : recognition.times.ms) {
    v1::StageTiming* t = out->add_timings();
    t->set_stage(stage);
    t->set_ms(ms);
  }
}

void MeasuredStereoExampleToProto(int64_t example_id, const StereoExample& example,
                                  v1::MeasuredStereoExample* out) {
  out->set_example_id(example_id);
  out->set_scale_m(example.scale_m);
  out->set_matches(example.matches);
  out->set_silhouette_scale_m(example.silhouette_scale_m);
  out->set_region_silhouette_scale_m(example.region_silhouette_scale_m);
  for (const ColourDescriptor::Region& r : example.colour.regions) {
    v1::Rgb* c = out->add_colours();
    c->set_r(r.mean(0));
    c->set_g(r.mean(1));
    c->set_b(r.mean(2));
    c->set_area_fraction(r.area_fraction);
  }
}

}  // namespace silhouette
