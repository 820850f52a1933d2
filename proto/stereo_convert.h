// Translation of the stereo messages of silhouette.v1 (Byeon 2010) to the
// library's types and back; the range messages are in proto/convert.h. Used by the
// server and the CLI. Every error is InvalidArgument naming the request field
// ("pair.right.raw.data: 921599 bytes, expected 921600"). Stateless; thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "proto/convert.h"
#include "silhouette/core/result.h"
#include "silhouette/stereo/recognise/stereo_measurer.h"
#include "silhouette/stereo/recognise/stereo_recogniser.h"
#include "silhouette/stereo/stereo_types.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// A colour image as CV_8UC3 BGR. `encoded`: PNG or JPEG only (other formats are
// refused, so the server runs two decoders), size read from the header and checked
// against limits.max_image_pixels before decoding; EXIF orientation is ignored (the
// calibration is for the pixels as stored). `raw`: encodings bgr8, rgb8, mono8 (mono
// becomes grey BGR), `step` 0 = width * channels, data exactly step * height bytes.
Result<cv::Mat> ColorImageFromProto(const v1::ColorImage& image, const ConvertLimits& limits,
                                    const std::string& field);
// As PNG, for the client. REQUIRES: CV_8UC3 or CV_8UC1.
void ColorImageToProto(const cv::Mat& image, v1::ColorImage* out);

// The width and height a PNG or JPEG header declares, without decoding; InvalidArgument
// naming `field` for other or truncated data.
Result<cv::Size> EncodedImageSize(const std::string& bytes, const std::string& field);

// Any of the three forms; "<field>: missing" when none is set. The values form is
// checked field by field ("pair.calibration.values.fx: must be positive"); the text
// forms' errors carry the parser's field ("pair.calibration.opencv_yaml: calibration.P2
// (0,3): ...").
Result<StereoCalibration> StereoCalibrationFromProto(const v1::StereoCalibrationSource& source,
                                                     const ConvertLimits& limits,
                                                     const std::string& field);

// Both images and the calibration. "<field>.right: 320x240, left is 640x480" when the
// sizes differ; the calibration's image size is checked too ("<field>.calibration:
// image size ... differs ...").
Result<StereoPair> StereoPairFromProto(const v1::StereoPair& pair, const ConvertLimits& limits,
                                       const std::string& field);

// A labelled training pair as it came: the object's mask over the left image (CV_8UC1,
// the same size; empty when the box or nothing marks it) or its box.
struct StereoExampleFromWire {
  StereoPair pair;
  cv::Mat mask;
  std::optional<cv::Rect> box;
};
Result<StereoExampleFromWire> StereoExampleFromProto(const v1::StereoExample& example,
                                                     const ConvertLimits& limits,
                                                     const std::string& field);

// STEREO_RULE_DEFAULT -> nullopt (the server's default); values outside the enum are
// InvalidArgument naming `field`.
Result<std::optional<StereoRule>> StereoRuleFromProto(v1::StereoRule rule,
                                                      const std::string& field);

// The ranked candidates (class names from `models`, which the candidates index), the
// answer, the best measurement's matches with both image points and the 3D point, its
// box, the mask (PNG, when `include_mask`) and the stage timings.
void StereoRecognitionToProto(const StereoRecognition& recognition,
                              const std::vector<StereoClassModel>& models, bool include_mask,
                              v1::RecognizeStereoResponse* out);

// One measured training pair as the AddStereoExamples response reports it.
void MeasuredStereoExampleToProto(int64_t example_id, const StereoExample& example,
                                  v1::MeasuredStereoExample* out);

}  // namespace silhouette
