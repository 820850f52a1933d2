#include "proto/stereo_convert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "silhouette/stereo/recognise/stereo_example_maker.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::DrawnRig;

// A 640x480 BGR image whose every pixel differs from its neighbours (so a channel swap
// or a wrong row stride shows).
cv::Mat Gradient(int width = 640, int height = 480) {
  cv::Mat bgr(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + 3 * y) % 256);
    }
  }
  return bgr;
}

std::string Encode(const cv::Mat& image, const std::string& ext) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

v1::ColorImage Raw(const cv::Mat& pixels, const std::string& encoding, uint32_t step = 0) {
  v1::ColorImage image;
  v1::RawImage* raw = image.mutable_raw();
  raw->set_width(pixels.cols);
  raw->set_height(pixels.rows);
  raw->set_encoding(encoding);
  raw->set_step(step);
  const size_t row = pixels.cols * pixels.elemSize();
  const size_t stride = step == 0 ? row : step;
  std::string data(stride * pixels.rows, '\x7f');
  for (int y = 0; y < pixels.rows; ++y) {
    std::memcpy(&data[y * stride], pixels.ptr(y), std::min(row, stride));  // short: a bad step
  }
  raw->set_data(data);
  return image;
}

void ExpectInvalid(const Status& s, const std::string& text) {
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find(text), std::string::npos) << s.ToString();
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(StereoConvertTest, EncodedAndRawImagesDecodeToBgr) {
  const cv::Mat bgr = Gradient();
  const ConvertLimits limits;
  v1::ColorImage png;
  png.set_encoded(Encode(bgr, ".png"));
  Result<cv::Mat> out = ColorImageFromProto(png, limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_TRUE(SameImage(*out, bgr));

  v1::ColorImage jpeg;
  jpeg.set_encoded(Encode(bgr, ".jpg"));
  out = ColorImageFromProto(jpeg, limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->size(), bgr.size());
  EXPECT_EQ(out->type(), CV_8UC3);
  EXPECT_LT(cv::norm(*out, bgr, cv::NORM_L1) / bgr.total() / 3, 8.0);  // lossy, but close

  out = ColorImageFromProto(Raw(bgr, "bgr8"), limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_TRUE(SameImage(*out, bgr));

  // rgb8 with padded rows (ROS step > width * 3).
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  out = ColorImageFromProto(Raw(rgb, "rgb8", 640 * 3 + 16), limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_TRUE(SameImage(*out, bgr));

  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  out = ColorImageFromProto(Raw(gray, "mono8"), limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->type(), CV_8UC3);
  EXPECT_EQ(out->at<cv::Vec3b>(100, 200), cv::Vec3b::all(gray.at<uint8_t>(100, 200)));

  // A grey PNG becomes BGR too.
  v1::ColorImage gray_png;
  gray_png.set_encoded(Encode(gray, ".png"));
  out = ColorImageFromProto(gray_png, limits, "pair.left");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->type(), CV_8UC3);
}

TEST(StereoConvertTest, BadImagesNameTheField) {
  const cv::Mat bgr = Gradient();
  const ConvertLimits limits;
  v1::ColorImage short_data = Raw(bgr, "bgr8");
  short_data.mutable_raw()->mutable_data()->pop_back();
  ExpectInvalid(ColorImageFromProto(short_data, limits, "pair.right").status(),
                "pair.right.raw.data: 921599 bytes, expected 921600");

  ExpectInvalid(ColorImageFromProto(Raw(bgr, "bgr8", 100), limits, "pair.left").status(),
                "pair.left.raw.step: 100 is less than width * channels = 1920");
  ExpectInvalid(ColorImageFromProto(Raw(bgr, "bgra8"), limits, "pair.left").status(),
                "pair.left.raw.encoding");
  v1::ColorImage no_width = Raw(bgr, "bgr8");
  no_width.mutable_raw()->set_width(0);
  ExpectInvalid(ColorImageFromProto(no_width, limits, "pair.left").status(),
                "pair.left.raw.width: must be positive");
  ExpectInvalid(ColorImageFromProto(v1::ColorImage(), limits, "pair.left").status(),
                "pair.left: missing");

  v1::ColorImage empty;
  empty.set_encoded("");
  ExpectInvalid(ColorImageFromProto(empty, limits, "pair.left").status(),
                "pair.left.encoded: empty");
  v1::ColorImage bmp;
  bmp.set_encoded(Encode(bgr, ".bmp"));
  ExpectInvalid(ColorImageFromProto(bmp, limits, "pair.left").status(),
                "pair.left.encoded: neither PNG nor JPEG");
  // A PNG header with a corrupt body, and a JPEG cut before its frame header.
  v1::ColorImage corrupt;
  std::string png = Encode(bgr, ".png");
  for (size_t i = 40; i < png.size(); ++i) png[i] = static_cast<char>(i * 7);
  corrupt.set_encoded(png);
  ExpectInvalid(ColorImageFromProto(corrupt, limits, "pair.left").status(), "pair.left.encoded");
  v1::ColorImage cut;
  cut.set_encoded(Encode(bgr, ".jpg").substr(0, 4));
  ExpectInvalid(ColorImageFromProto(cut, limits, "pair.left").status(), "pair.left.encoded");

  // The pixel limit holds before decoding, for both forms.
  ConvertLimits tiny;
  tiny.max_image_pixels = 640 * 480 - 1;
  v1::ColorImage ok_png;
  ok_png.set_encoded(Encode(bgr, ".png"));
  ExpectInvalid(ColorImageFromProto(ok_png, tiny, "pair.left").status(),
                "307200 pixels exceeds the limit");
  ExpectInvalid(ColorImageFromProto(Raw(bgr, "bgr8"), tiny, "pair.left").status(),
                "307200 pixels exceeds the limit");
}

TEST(StereoConvertTest, EncodedImageSizeReadsHeadersOnly) {
  const cv::Mat bgr = Gradient(333, 77);
  for (const char* ext : {".png", ".jpg"}) {
    const std::string bytes = Encode(bgr, ext);
    Result<cv::Size> size = EncodedImageSize(bytes, "f");
    ASSERT_TRUE(size.ok()) << ext << ": " << size.status().ToString();
    EXPECT_EQ(*size, cv::Size(333, 77)) << ext;
  }
  // A PNG claiming 100000 x 100000 pixels is refused from its 24 header bytes.
  std::string bomb = Encode(bgr, ".png").substr(0, 24);
  for (int at : {16, 20}) {
    bomb[at] = 0, bomb[at + 1] = 0x01, bomb[at + 2] = static_cast<char>(0x86),
    bomb[at + 3] = static_cast<char>(0xA0);
  }
  Result<cv::Size> size = EncodedImageSize(bomb, "f");
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(*size, cv::Size(100000, 100000));
  v1::ColorImage image;
  image.set_encoded(bomb);
  ExpectInvalid(ColorImageFromProto(image, ConvertLimits{}, "pair.left").status(),
                "10000000000 pixels exceeds the limit of 16777216");
}

TEST(StereoConvertTest, CalibrationInEveryForm) {
  const StereoCalibration rig = DrawnRig();
  const ConvertLimits limits;
  v1::StereoCalibrationSource values;
  v1::StereoCalibration* v = values.mutable_values();
  v->set_fx(rig.fx);
  v->set_fy(rig.fy);
  v->set_cx(rig.cx);
  v->set_cy(rig.cy);
  v->set_baseline_m(rig.baseline_m);
  v->set_width(640);
  v->set_height(480);
  v1::StereoCalibrationSource opencv;
  opencv.set_opencv_yaml(testing::OpenCvRigYaml(rig));
  v1::StereoCalibrationSource ros;
  ros.mutable_ros_camera_info()->set_left_yaml(testing::RosCameraInfoYaml(rig, false));
  ros.mutable_ros_camera_info()->set_right_yaml(testing::RosCameraInfoYaml(rig, true));
  for (const v1::StereoCalibrationSource* source : {&values, &opencv, &ros}) {
    Result<StereoCalibration> c = StereoCalibrationFromProto(*source, limits, "pair.calibration");
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_DOUBLE_EQ(c->fx, rig.fx);
    EXPECT_DOUBLE_EQ(c->cy, rig.cy);
    EXPECT_NEAR(c->baseline_m, rig.baseline_m, 1e-12);
    EXPECT_EQ(c->width, 640);
    EXPECT_EQ(c->height, 480);
  }

  ExpectInvalid(StereoCalibrationFromProto({}, limits, "pair.calibration").status(),
                "pair.calibration: missing");
  v->set_baseline_m(0);
  ExpectInvalid(StereoCalibrationFromProto(values, limits, "pair.calibration").status(),
                "pair.calibration.values.baseline_m: must be positive");
  v->set_baseline_m(0.12);
  v->set_height(0);
  ExpectInvalid(StereoCalibrationFromProto(values, limits, "pair.calibration").status(),
                "pair.calibration.values.width");
  opencv.set_opencv_yaml("%YAML:1.0\nP1: 3\n");
  ExpectInvalid(StereoCalibrationFromProto(opencv, limits, "pair.calibration").status(),
                "pair.calibration.opencv_yaml: calibration.P1");
  ros.mutable_ros_camera_info()->set_right_yaml("");
  ExpectInvalid(StereoCalibrationFromProto(ros, limits, "pair.calibration").status(),
                "pair.calibration.ros_camera_info");
  ConvertLimits short_text;
  short_text.max_calibration_bytes = 10;
  opencv.set_opencv_yaml(testing::OpenCvRigYaml(rig));
  ExpectInvalid(StereoCalibrationFromProto(opencv, short_text, "pair.calibration").status(),
                "pair.calibration.opencv_yaml:");
}

v1::StereoPair WirePair(const StereoPair& pair) {
  v1::StereoPair out;
  ColorImageToProto(pair.left, out.mutable_left());
  ColorImageToProto(pair.right, out.mutable_right());
  out.mutable_calibration()->set_opencv_yaml(testing::OpenCvRigYaml(pair.calibration));
  return out;
}

TEST(StereoConvertTest, PairsAreCheckedAsOne) {
  const testing::DrawnStereoScene scene =
      testing::DrawStereoScene(testing::SquareOutline(0.3), 1.2, testing::kDrawnRed, 1);
  const ConvertLimits limits;
  Result<StereoPair> pair = StereoPairFromProto(WirePair(scene.pair), limits, "pair");
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_TRUE(SameImage(pair->left, scene.pair.left));
  EXPECT_TRUE(SameImage(pair->right, scene.pair.right));
  EXPECT_DOUBLE_EQ(pair->calibration.baseline_m, testing::kRigBaselineM);

  v1::StereoPair other_size = WirePair(scene.pair);
  cv::Mat small;
  cv::resize(scene.pair.right, small, cv::Size(320, 240));
  ColorImageToProto(small, other_size.mutable_right());
  ExpectInvalid(StereoPairFromProto(other_size, limits, "pair").status(),
                "pair.right: 320x240, left is 640x480");

  v1::StereoPair no_calibration = WirePair(scene.pair);
  no_calibration.clear_calibration();
  ExpectInvalid(StereoPairFromProto(no_calibration, limits, "pair").status(),
                "pair.calibration: missing");

  // Both images 320x240 while the calibration is for 640x480.
  v1::StereoPair wrong_rig = WirePair(scene.pair);
  ColorImageToProto(small, wrong_rig.mutable_left());
  ColorImageToProto(small, wrong_rig.mutable_right());
  ExpectInvalid(StereoPairFromProto(wrong_rig, limits, "pair").status(),
                "pair.calibration: image size 320x240 differs");

  v1::StereoPair no_left = WirePair(scene.pair);
  no_left.clear_left();
  ExpectInvalid(StereoPairFromProto(no_left, limits, "pair").status(), "pair.left: missing");
}

TEST(StereoConvertTest, ExamplesCarryTheirMarking) {
  const testing::DrawnStereoScene scene =
      testing::DrawStereoScene(testing::SquareOutline(0.3), 1.2, testing::kDrawnRed, 1);
  const ConvertLimits limits;
  v1::StereoExample example;
  *example.mutable_pair() = WirePair(scene.pair);
  GrayImageToProto(scene.mask, example.mutable_mask());
  Result<StereoExampleFromWire> in = StereoExampleFromProto(example, limits, "examples[0]");
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  EXPECT_TRUE(SameImage(in->mask, scene.mask));
  EXPECT_FALSE(in->box.has_value());

  example.mutable_bbox()->set_x(10);
  example.mutable_bbox()->set_y(20);
  example.mutable_bbox()->set_width(30);
  example.mutable_bbox()->set_height(40);
  in = StereoExampleFromProto(example, limits, "examples[0]");
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  EXPECT_TRUE(in->mask.empty());
  ASSERT_TRUE(in->box.has_value());
  EXPECT_EQ(*in->box, cv::Rect(10, 20, 30, 40));

  cv::Mat small_mask;
  cv::resize(scene.mask, small_mask, cv::Size(320, 240));
  GrayImageToProto(small_mask, example.mutable_mask());
  ExpectInvalid(StereoExampleFromProto(example, limits, "examples[2]").status(),
                "examples[2].mask: 320x240, the left image is 640x480");
  GrayImageToProto(cv::Mat1b::zeros(480, 640), example.mutable_mask());
  ExpectInvalid(StereoExampleFromProto(example, limits, "examples[2]").status(),
                "examples[2].mask: marks no pixel");
  example.clear_pair();
  ExpectInvalid(StereoExampleFromProto(example, limits, "examples[1]").status(),
                "examples[1].pair: missing");
}

TEST(StereoConvertTest, Rules) {
  EXPECT_FALSE(StereoRuleFromProto(v1::STEREO_RULE_DEFAULT, "rule")->has_value());
  EXPECT_EQ(**StereoRuleFromProto(v1::STEREO_RULE_THESIS, "rule"), StereoRule::kThesis);
  EXPECT_EQ(**StereoRuleFromProto(v1::STEREO_RULE_FUSED, "rule"), StereoRule::kFused);
  ExpectInvalid(StereoRuleFromProto(static_cast<v1::StereoRule>(7), "rule").status(),
                "rule: unknown stereo rule 7");
}

TEST(StereoConvertTest, RecognitionResponseCarriesCandidatesMatchesAndMask) {
  using testing::DrawStereoScene;
  using testing::SquareOutline;
  const auto small = DrawStereoScene(SquareOutline(0.15), 0.8, testing::kDrawnRed, 4);
  const auto large = DrawStereoScene(SquareOutline(0.4), 1.6, testing::kDrawnRed, 5);
  const StereoExampleMaker maker({});
  const StereoRecogniser recogniser({});
  Result<StereoExample> es = maker.Make(small.pair, small.mask);
  Result<StereoExample> el = maker.Make(large.pair, large.mask);
  ASSERT_TRUE(es.ok() && el.ok());
  const std::vector<StereoClassModel> models = {*recogniser.Prepare({1, "small", {*es}}),
                                                *recogniser.Prepare({2, "large", {*el}})};
  const auto test = DrawStereoScene(SquareOutline(0.4), 1.3, testing::kDrawnRed, 6);
  Result<StereoRecognition> r = recogniser.Recognise(test.pair, models);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->measurement.has_value());

  v1::RecognizeStereoResponse out;
  StereoRecognitionToProto(*r, models, /*include_mask=*/true, &out);
  EXPECT_EQ(out.class_name(), "large");
  ASSERT_EQ(out.candidates_size(), 2);
  EXPECT_EQ(out.candidates(0).class_name(), "large");
  EXPECT_EQ(out.candidates(1).class_name(), "small");
  EXPECT_TRUE(out.candidates(0).accepted());
  EXPECT_TRUE(out.candidates(0).measured());
  EXPECT_DOUBLE_EQ(out.candidates(0).error_p(), r->candidates[0].error_p);
  EXPECT_DOUBLE_EQ(out.candidates(0).colour_similarity(), r->candidates[0].colour_similarity);
  EXPECT_DOUBLE_EQ(out.candidates(0).shape_similarity(), r->candidates[0].shape_similarity);
  EXPECT_DOUBLE_EQ(out.candidates(0).train_scale_m(), models[1].train_scale_m);
  EXPECT_DOUBLE_EQ(out.candidates(0).train_silhouette_scale_m(),
                   models[1].train_silhouette_scale_m);
  EXPECT_GT(models[1].train_region_silhouette_scale_m, 0);
  EXPECT_DOUBLE_EQ(out.candidates(0).train_region_silhouette_scale_m(),
                   models[1].train_region_silhouette_scale_m);
  EXPECT_DOUBLE_EQ(out.scale_m(), r->measurement->scale.scale_m);
  const StereoMeasurement& m = *r->measurement;
  ASSERT_EQ(out.matches_size(), static_cast<int>(m.matches.size()));
  ASSERT_GE(out.matches_size(), 2);
  for (int i = 0; i < out.matches_size(); ++i) {
    const StereoMatch& match = m.matches[i];
    EXPECT_EQ(out.matches(i).left().x(), cvRound(m.left_features[match.left].point.x));
    EXPECT_EQ(out.matches(i).right().y(), cvRound(m.right_features[match.right].point.y));
    EXPECT_DOUBLE_EQ(out.matches(i).point().z(), match.point.z());
    EXPECT_NEAR(out.matches(i).point().z(), 1.3, 0.1);  // the drawn depth
  }
  EXPECT_EQ(out.bbox().width(), m.left.box.width);
  Result<cv::Mat1b> mask = GrayImageFromProto(out.mask(), "mask");
  ASSERT_TRUE(mask.ok()) << mask.status().ToString();
  EXPECT_TRUE(SameImage(*mask, m.left.mask));
  std::set<std::string> stages;
  for (const auto& t : out.timings()) stages.insert(t.stage());
  for (const char* s : {"colour", "curve_features", "matching", "scale"}) {
    EXPECT_TRUE(stages.count(s)) << s;
  }

  v1::RecognizeStereoResponse no_mask;
  StereoRecognitionToProto(*r, models, /*include_mask=*/false, &no_mask);
  EXPECT_FALSE(no_mask.has_mask());
  EXPECT_EQ(no_mask.matches_size(), out.matches_size());

  // What the fused rule says of its depth checks reaches the client.
  StereoRecognition checked = *r;
  checked.candidates[0].relief_step_fraction = 0.42;
  checked.candidates[1].background_cut = true;
  checked.candidates[1].flat = true;
  checked.candidates[1].relief_step_fraction = 0.02;
  v1::RecognizeStereoResponse depth;
  StereoRecognitionToProto(checked, models, /*include_mask=*/false, &depth);
  EXPECT_DOUBLE_EQ(depth.candidates(0).relief_step_fraction(), 0.42);
  EXPECT_FALSE(depth.candidates(0).flat());
  EXPECT_FALSE(depth.candidates(0).background_cut());
  EXPECT_TRUE(depth.candidates(1).flat());
  EXPECT_TRUE(depth.candidates(1).background_cut());
  EXPECT_DOUBLE_EQ(depth.candidates(1).relief_step_fraction(), 0.02);
}

TEST(StereoConvertTest, MeasuredExample) {
  StereoExample e;
  e.scale_m = 0.42;
  e.silhouette_scale_m = 0.5;
  e.region_silhouette_scale_m = 0.4;
  e.matches = 9;
  e.colour.regions.push_back({Rgb(200, 30, 40), 3, 0.75});
  e.colour.regions.push_back({Rgb(10, 20, 250), 12, 0.25});
  v1::MeasuredStereoExample out;
  MeasuredStereoExampleToProto(17, e, &out);
  EXPECT_EQ(out.example_id(), 17);
  EXPECT_DOUBLE_EQ(out.scale_m(), 0.42);
  EXPECT_DOUBLE_EQ(out.silhouette_scale_m(), 0.5);
  EXPECT_DOUBLE_EQ(out.region_silhouette_scale_m(), 0.4);
  EXPECT_EQ(out.matches(), 9);
  ASSERT_EQ(out.colours_size(), 2);
  EXPECT_DOUBLE_EQ(out.colours(0).r(), 200);
  EXPECT_DOUBLE_EQ(out.colours(1).b(), 250);
  EXPECT_DOUBLE_EQ(out.colours(1).area_fraction(), 0.25);
}

}  // namespace
}  // namespace silhouette
