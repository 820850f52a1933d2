#include "client/stereo_commands.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "client/stereo_annotate.h"
#include "proto/stereo_convert.h"
#include "silhouette/scan/readers/reader_internal.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {
namespace {

// The file's bytes when they are PNG or JPEG (what the server decodes); any other image
// OpenCV reads, re-encoded as PNG.
Result<std::string> ReadEncodedImage(const std::string& path, bool gray) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::string bytes, internal::ReadWholeFile(path));
  if (EncodedImageSize(bytes, path).ok()) return bytes;
  const cv::Mat image = cv::imread(path, gray ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (image.empty()) return Status::InvalidArgument(path + ": not an image OpenCV can read");
  std::vector<uchar> png;
  cv::imencode(".png", image, png);
  return std::string(png.begin(), png.end());
}

Status ReadColorImage(const std::string& path, v1::ColorImage* out) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::string bytes, ReadEncodedImage(path, false));
  out->set_encoded(std::move(bytes));
  return Status::Ok();
}

Status FillCalibration(const std::string& opencv_file, const std::string& ros_left,
                       const std::string& ros_right, v1::StereoCalibrationSource* out) {
  const bool ros = !ros_left.empty() || !ros_right.empty();
  if (!opencv_file.empty() && ros) {
    return Status::InvalidArgument("give --calibration or --ros-left/--ros-right, not both");
  }
  if (!opencv_file.empty()) {
    SILHOUETTE_ASSIGN_OR_RETURN(*out->mutable_opencv_yaml(), internal::ReadWholeFile(opencv_file));
    return Status::Ok();
  }
  if (ros) {
    if (ros_left.empty() || ros_right.empty()) {
      return Status::InvalidArgument("--ros-left and --ros-right go together");
    }
    v1::RosCameraInfoPair* pair = out->mutable_ros_camera_info();
    SILHOUETTE_ASSIGN_OR_RETURN(*pair->mutable_left_yaml(), internal::ReadWholeFile(ros_left));
    SILHOUETTE_ASSIGN_OR_RETURN(*pair->mutable_right_yaml(), internal::ReadWholeFile(ros_right));
    return Status::Ok();
  }
  return Status::InvalidArgument(
      "a calibration is needed: --calibration FILE (OpenCV stereoRectify output) or "
      "--ros-left FILE --ros-right FILE (ROS CameraInfo)");
}

Result<cv::Rect> ParseBox(const std::string& text) {
  std::vector<int> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return Status::InvalidArgument("--box " + text + ": '" + item + "' is not an integer");
    }
  }
  if (v.size() != 4) return Status::InvalidArgument("--box " + text + ": expects x,y,w,h");
  return cv::Rect(v[0], v[1], v[2], v[3]);
}

void AddCalibrationOptions(CLI::App* app, std::string* opencv, std::string* left,
                           std::string* right) {
  app->add_option("--calibration", *opencv,
                  "OpenCV FileStorage (YAML/XML/JSON) with P1, P2 (stereoRectify) or M1, T")
      ->check(CLI::ExistingFile);
  app->add_option("--ros-left", *left, "ROS CameraInfo YAML of the left camera")
      ->check(CLI::ExistingFile);
  app->add_option("--ros-right", *right, "ROS CameraInfo YAML of the right camera")
      ->check(CLI::ExistingFile);
}

void PrintCandidates(const v1::RecognizeStereoResponse& r) {
  if (r.class_name().empty()) {
    std::printf("answer: none accepted\n");
  } else {
    std::printf("answer: %s, silhouette scale %.3f m, D %.3f m from %d matches, bbox %d,%d %dx%d\n",
                r.class_name().c_str(), r.silhouette_scale_m(), r.scale_m(), r.matches_size(),
                r.bbox().x(), r.bbox().y(), r.bbox().width(), r.bbox().height());
  }
  std::printf("%-20s %7s %7s %7s %7s %7s %9s %9s %9s %9s %s\n", "class", "score", "silErrP",
              "errorP", "colour", "shape", "sil[m]", "trainS[m]", "D[m]", "trainD[m]", "accepted");
  for (const v1::StereoCandidate& c : r.candidates()) {
    if (!c.measured()) {
      std::printf("%-20s %7s %7s %7s %7s %7s %9s %9.3f %9s %9.3f %-3s  (%s)\n",
                  c.class_name().c_str(), "-", "-", "-", "-", "-", "-",
                  c.train_silhouette_scale_m(), "-", c.train_scale_m(), "no", c.why_not().c_str());
      continue;
    }
    std::printf("%-20s %7.3f %7.2f %7.2f %7.3f %7.3f %9.3f %9.3f %9.3f %9.3f %s\n",
                c.class_name().c_str(), c.score(), c.silhouette_error_p(), c.error_p(),
                c.colour_similarity(), c.shape_similarity(), c.silhouette_scale_m(),
                c.train_silhouette_scale_m(), c.scale_m(), c.train_scale_m(),
                c.accepted() ? "yes" : "no");
  }
  std::printf("stages:");
  for (const auto& t : r.timings()) std::printf(" %s %.2f ms", t.stage().c_str(), t.ms());
  std::printf("\n");
}

}  // namespace

StereoCommands::StereoCommands(CLI::App& app) {
  stereo_ = app.add_subcommand("stereo", "Stereo pairs of non-textured objects (Byeon 2010)");
  stereo_->require_subcommand(1);

  add_ = stereo_->add_subcommand(
      "add", "Register labelled stereo pairs with a class (all pairs in one call: all or none)");
  add_->add_option("--class", class_name_, "Class (create it first: class create)")->required();
  add_->add_option("--left", add_left_, "Left image (PNG/JPEG; repeatable, one per pair)")
      ->required()
      ->check(CLI::ExistingFile);
  add_->add_option("--right", add_right_, "Right image, rectified with the left (repeatable)")
      ->required()
      ->check(CLI::ExistingFile);
  add_->add_option("--mask", masks_, "Object mask over the left image (nonzero; one per pair)")
      ->check(CLI::ExistingFile);
  add_->add_option("--box", boxes_, "Object box in the left image: x,y,w,h (one per pair)");
  AddCalibrationOptions(add_, &add_calibration_.opencv_file, &add_calibration_.ros_left,
                        &add_calibration_.ros_right);

  recognize_ = stereo_->add_subcommand("recognize", "Recognise the object in a stereo pair");
  recognize_->add_option("--left", left_, "Left image (PNG/JPEG)")
      ->required()
      ->check(CLI::ExistingFile);
  recognize_->add_option("--right", right_, "Right image, rectified with the left")
      ->required()
      ->check(CLI::ExistingFile);
  recognize_->add_option("--class", classes_, "Only try these classes (repeatable)");
  recognize_->add_option("--rule", rule_, "Decision rule (default: the server's, fused)")
      ->check(CLI::IsMember({"thesis", "fused"}));
  recognize_->add_option("--annotate", annotate_path_,
                         "Write left | right with the mask outline and matched features (PNG)");
  AddCalibrationOptions(recognize_, &calibration_.opencv_file, &calibration_.ros_left,
                        &calibration_.ros_right);
}

int StereoCommands::Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const {
  if (add_->parsed()) return Add(g, channel);
  if (recognize_->parsed()) return Recognize(g, channel);
  return 1;
}

int StereoCommands::Add(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const {
  const size_t n = add_left_.size();
  if (add_right_.size() != n) {
    return Fail(Status::InvalidArgument("--left given " + std::to_string(n) + " times, --right " +
                                        std::to_string(add_right_.size())));
  }
  if (masks_.empty() == boxes_.empty()) {
    return Fail(Status::InvalidArgument("mark the object of each pair with --mask or --box"));
  }
  const size_t marks = masks_.empty() ? boxes_.size() : masks_.size();
  if (marks != n) {
    return Fail(Status::InvalidArgument(std::to_string(n) + " pairs but " + std::to_string(marks) +
                                        " markings (one per pair)"));
  }
  v1::AddStereoExamplesRequest req;
  req.set_class_name(class_name_);
  for (size_t i = 0; i < n; ++i) {
    v1::StereoExample* ex = req.add_examples();
    v1::StereoPair* pair = ex->mutable_pair();
    if (Status s = ReadColorImage(add_left_[i], pair->mutable_left()); !s.ok()) return Fail(s);
    if (Status s = ReadColorImage(add_right_[i], pair->mutable_right()); !s.ok()) return Fail(s);
    if (Status s = FillCalibration(add_calibration_.opencv_file, add_calibration_.ros_left,
                                   add_calibration_.ros_right, pair->mutable_calibration());
        !s.ok()) {
      return Fail(s);
    }
    if (!masks_.empty()) {
      Result<std::string> mask = ReadEncodedImage(masks_[i], true);
      if (!mask.ok()) return Fail(mask.status());
      ex->mutable_mask()->set_png(std::move(mask).value());
    } else {
      Result<cv::Rect> box = ParseBox(boxes_[i]);
      if (!box.ok()) return Fail(box.status());
      ex->mutable_bbox()->set_x(box->x);
      ex->mutable_bbox()->set_y(box->y);
      ex->mutable_bbox()->set_width(box->width);
      ex->mutable_bbox()->set_height(box->height);
    }
  }
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  v1::AddStereoExamplesResponse resp;
  grpc::Status s = v1::Models::NewStub(channel)->AddStereoExamples(&ctx, req, &resp);
  if (!s.ok()) return Fail(s);
  if (g.json) {
    PrintJson(resp);
    return 0;
  }
  std::printf(
      "added %d stereo pairs to %s; its silhouette scale is now %.3f m, its trainD %.3f m\n",
      resp.examples_size(), class_name_.c_str(), resp.class_silhouette_scale_m(),
      resp.class_scale_m());
  for (int i = 0; i < resp.examples_size(); ++i) {
    const v1::MeasuredStereoExample& e = resp.examples(i);
    std::printf(
        "  %s: id %lld, silhouette scale %.3f m (of its colours' region %.3f m), D %.3f m from "
        "%d matches, colours",
        add_left_[i].c_str(), static_cast<long long>(e.example_id()), e.silhouette_scale_m(),
        e.region_silhouette_scale_m(), e.scale_m(), e.matches());
    for (const v1::Rgb& c : e.colours()) {
      std::printf(" (%.0f,%.0f,%.0f) %.0f%%", c.r(), c.g(), c.b(), 100 * c.area_fraction());
    }
    std::printf("\n");
  }
  return 0;
}

int StereoCommands::Recognize(const GlobalFlags& g,
                              const std::shared_ptr<grpc::Channel>& channel) const {
  v1::RecognizeStereoRequest req;
  v1::StereoPair* pair = req.mutable_pair();
  if (Status s = ReadColorImage(left_, pair->mutable_left()); !s.ok()) return Fail(s);
  if (Status s = ReadColorImage(right_, pair->mutable_right()); !s.ok()) return Fail(s);
  if (Status s = FillCalibration(calibration_.opencv_file, calibration_.ros_left,
                                 calibration_.ros_right, pair->mutable_calibration());
      !s.ok()) {
    return Fail(s);
  }
  for (const std::string& c : classes_) req.add_classes(c);
  if (rule_ == "thesis") req.set_rule(v1::STEREO_RULE_THESIS);
  if (rule_ == "fused") req.set_rule(v1::STEREO_RULE_FUSED);
  req.set_return_mask(!annotate_path_.empty());
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  v1::RecognizeStereoResponse resp;
  grpc::Status s = v1::Recognition::NewStub(channel)->RecognizeStereo(&ctx, req, &resp);
  if (!s.ok()) return Fail(s);
  if (!annotate_path_.empty()) {
    Result<StereoPair> images = StereoPairFromProto(req.pair(), ConvertLimits{}, "pair");
    if (!images.ok()) return Fail(images.status());
    if (Status a = WriteStereoAnnotation(images->left, images->right, resp, annotate_path_);
        !a.ok()) {
      return Fail(a);
    }
  }
  if (g.json) {
    v1::RecognizeStereoResponse brief = resp;
    brief.clear_mask();  // the mask goes to --annotate, not the terminal
    PrintJson(brief);
    return 0;
  }
  PrintCandidates(resp);
  return 0;
}

}  // namespace silhouette
