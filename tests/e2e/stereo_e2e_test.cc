// The stereo pipeline end to end through the real server binary on 127.0.0.1:
// register stereo classes from drawn pairs over RPC, recognise a new pair, restart and
// recognise it again from the store; every bad input of the "Bad input" list;
// and the `silhouette stereo` CLI against the server.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "proto/stereo_convert.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::DrawnStereoScene;
using testing::DrawStereoScene;
using testing::kDrawnBlue;
using testing::kDrawnRed;
using testing::ServerProcess;
using testing::SquareOutline;

std::filesystem::path TempDir() {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("silhouette_stereo_e2e_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

std::string TempStore(const std::string& name) {
  const auto path = TempDir() / name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  return path.string();
}

grpc::Status Call(const std::function<grpc::Status(grpc::ClientContext*)>& f) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  return f(&ctx);
}

// The pair as a robot sends it: PNG images and the rig as OpenCV's stereoRectify file.
v1::StereoPair Wire(const StereoPair& pair) {
  v1::StereoPair out;
  ColorImageToProto(pair.left, out.mutable_left());
  ColorImageToProto(pair.right, out.mutable_right());
  out.mutable_calibration()->set_opencv_yaml(testing::OpenCvRigYaml(pair.calibration));
  return out;
}

v1::StereoExample MaskedExample(const DrawnStereoScene& s) {
  v1::StereoExample e;
  *e.mutable_pair() = Wire(s.pair);
  GrayImageToProto(s.mask, e.mutable_mask());
  return e;
}

const DrawnStereoScene& Small() {
  static const DrawnStereoScene s = DrawStereoScene(SquareOutline(0.15), 0.8, kDrawnRed, 4);
  return s;
}
const DrawnStereoScene& Large() {
  static const DrawnStereoScene s = DrawStereoScene(SquareOutline(0.4), 1.6, kDrawnRed, 5);
  return s;
}
const DrawnStereoScene& TestPair() {  // the large square, nearer and dimmer
  static const DrawnStereoScene s = DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnRed, 6, 0.8);
  return s;
}

class StereoE2eTest : public ::testing::Test {
 protected:
  static void TearDownTestSuite() { std::filesystem::remove_all(TempDir()); }

  void Start(const std::string& store) {
    server_ = std::make_unique<ServerProcess>(store, std::vector<std::string>{"--no-seed-class"});
    ASSERT_TRUE(server_->ok()) << server_->log();
    models_ = v1::Models::NewStub(server_->Channel());
    recognition_ = v1::Recognition::NewStub(server_->Channel());
  }

  grpc::Status CreateClass(const std::string& name) {
    v1::CreateClassRequest req;
    req.set_name(name);
    v1::ClassInfo info;
    return Call([&](grpc::ClientContext* ctx) { return models_->CreateClass(ctx, req, &info); });
  }

  grpc::Status Add(const std::string& name, const std::vector<v1::StereoExample>& examples,
                   v1::AddStereoExamplesResponse* resp) {
    v1::AddStereoExamplesRequest req;
    req.set_class_name(name);
    for (const auto& e : examples) *req.add_examples() = e;
    return Call(
        [&](grpc::ClientContext* ctx) { return models_->AddStereoExamples(ctx, req, resp); });
  }

  grpc::Status Recognize(const v1::RecognizeStereoRequest& req, v1::RecognizeStereoResponse* resp) {
    return Call(
        [&](grpc::ClientContext* ctx) { return recognition_->RecognizeStereo(ctx, req, resp); });
  }

  grpc::Status Recognize(const v1::StereoPair& pair, v1::RecognizeStereoResponse* resp) {
    v1::RecognizeStereoRequest req;
    *req.mutable_pair() = pair;
    return Recognize(req, resp);
  }

  v1::ClassInfo GetClass(const std::string& name) {
    v1::GetClassRequest req;
    req.set_name(name);
    v1::ClassInfo info;
    EXPECT_TRUE(
        Call([&](grpc::ClientContext* ctx) { return models_->GetClass(ctx, req, &info); }).ok());
    return info;
  }

  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<v1::Models::Stub> models_;
  std::unique_ptr<v1::Recognition::Stub> recognition_;
};

TEST_F(StereoE2eTest, AddRecogniseRestartRecognise) {
  const std::string store = TempStore("flow.db");
  v1::RecognizeStereoResponse before;
  Start(store);
  ASSERT_TRUE(CreateClass("small").ok());
  ASSERT_TRUE(CreateClass("large").ok());
  v1::AddStereoExamplesResponse added;
  ASSERT_TRUE(Add("small", {MaskedExample(Small())}, &added).ok());
  // The large class's pair as raw rgb8 pixels with the rig as two ROS CameraInfo files.
  v1::StereoExample raw = MaskedExample(Large());
  for (auto [image, side] : {std::pair{&Large().pair.left, raw.mutable_pair()->mutable_left()},
                             std::pair{&Large().pair.right, raw.mutable_pair()->mutable_right()}}) {
    cv::Mat rgb;
    cv::cvtColor(*image, rgb, cv::COLOR_BGR2RGB);
    v1::RawImage* r = side->mutable_raw();
    r->set_width(rgb.cols);
    r->set_height(rgb.rows);
    r->set_encoding("rgb8");
    r->set_data(std::string(reinterpret_cast<const char*>(rgb.data), rgb.total() * 3));
  }
  v1::RosCameraInfoPair* ros = raw.mutable_pair()->mutable_calibration()->mutable_ros_camera_info();
  ros->set_left_yaml(testing::RosCameraInfoYaml(Large().pair.calibration, false));
  ros->set_right_yaml(testing::RosCameraInfoYaml(Large().pair.calibration, true));
  grpc::Status s = Add("large", {raw}, &added);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(added.examples_size(), 1);
  EXPECT_GT(added.examples(0).example_id(), 0);
  EXPECT_NEAR(added.examples(0).scale_m(), Large().true_scale, 0.03 * Large().true_scale);
  EXPECT_GE(added.examples(0).matches(), 4);
  ASSERT_EQ(added.examples(0).colours_size(), 1);
  EXPECT_NEAR(added.examples(0).colours(0).r(), 200, 3);  // kDrawnRed is BGR (30, 30, 200)
  EXPECT_NEAR(added.examples(0).colours(0).b(), 30, 3);
  EXPECT_DOUBLE_EQ(added.class_scale_m(), added.examples(0).scale_m());

  const v1::ClassInfo info = GetClass("large");
  EXPECT_EQ(info.num_stereo_examples(), 1);
  EXPECT_DOUBLE_EQ(info.stereo_scale_m(), added.class_scale_m());
  EXPECT_EQ(info.num_examples(), 0);

  v1::RecognizeStereoRequest req;
  *req.mutable_pair() = Wire(TestPair().pair);
  req.set_return_mask(true);
  s = Recognize(req, &before);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(before.class_name(), "large");
  ASSERT_EQ(before.candidates_size(), 2);
  EXPECT_EQ(before.candidates(0).class_name(), "large");
  EXPECT_TRUE(before.candidates(0).accepted());
  EXPECT_LT(before.candidates(0).error_p(), 3);
  EXPECT_GT(before.candidates(0).colour_similarity(), 0.8);
  EXPECT_GT(before.candidates(0).score(), before.candidates(1).score());
  EXPECT_GT(before.candidates(1).error_p(), 30);
  EXPECT_NEAR(before.scale_m(), TestPair().true_scale, 0.03 * TestPair().true_scale);
  ASSERT_GE(before.matches_size(), 2);
  for (const auto& m : before.matches()) {
    EXPECT_NEAR(m.point().z(), 1.3, 0.1);
    EXPECT_GT(m.left().x(), m.right().x());  // positive disparity
  }
  Result<cv::Mat1b> mask = GrayImageFromProto(before.mask(), "mask");
  ASSERT_TRUE(mask.ok()) << mask.status().ToString();
  EXPECT_NEAR(cv::countNonZero(*mask), cv::countNonZero(TestPair().mask),
              0.05 * cv::countNonZero(TestPair().mask));
  EXPECT_GT(before.timings_size(), 0);
  // The thesis's rule, asked for by name, agrees here.
  req.set_rule(v1::STEREO_RULE_THESIS);
  v1::RecognizeStereoResponse thesis;
  ASSERT_TRUE(Recognize(req, &thesis).ok());
  EXPECT_EQ(thesis.class_name(), "large");
  ASSERT_EQ(thesis.candidates_size(), 2);
  EXPECT_FALSE(thesis.candidates(1).accepted());  // errorP beyond the thesis rule's limit
  EXPECT_EQ(server_->Stop(), 0) << server_->log();

  Start(store);
  v1::RecognizeStereoResponse after;
  s = Recognize(Wire(TestPair().pair), &after);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(after.class_name(), "large");
  EXPECT_NEAR(after.scale_m(), before.scale_m(), 1e-9);
  EXPECT_EQ(GetClass("large").num_stereo_examples(), 1);
  EXPECT_FALSE(after.has_mask());  // not asked for
}

void ExpectStatus(const grpc::Status& s, grpc::StatusCode code, const std::string& text) {
  EXPECT_EQ(s.error_code(), code) << s.error_message();
  EXPECT_NE(s.error_message().find(text), std::string::npos) << s.error_message();
}

// Each bad stereo input gets its code and a message naming the field or the cause;
// nothing stored changes and the server keeps serving.
TEST_F(StereoE2eTest, BadInputsGetClearStatuses) {
  Start(TempStore("bad.db"));
  ASSERT_TRUE(CreateClass("large").ok());
  v1::AddStereoExamplesResponse added;
  ASSERT_TRUE(Add("large", {MaskedExample(Large())}, &added).ok());
  v1::RecognizeStereoResponse resp;

  v1::StereoPair other_size = Wire(TestPair().pair);
  cv::Mat half;
  cv::resize(TestPair().pair.right, half, cv::Size(320, 240));
  ColorImageToProto(half, other_size.mutable_right());
  ExpectStatus(Recognize(other_size, &resp), grpc::StatusCode::INVALID_ARGUMENT,
               "pair.right: 320x240, left is 640x480");

  const DrawnStereoScene unrectified =
      DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnRed, 6, 1.0, /*right_row_shift=*/40);
  ExpectStatus(Recognize(Wire(unrectified.pair), &resp), grpc::StatusCode::FAILED_PRECONDITION,
               "unrectified");

  v1::StereoPair no_calibration = Wire(TestPair().pair);
  no_calibration.clear_calibration();
  ExpectStatus(Recognize(no_calibration, &resp), grpc::StatusCode::INVALID_ARGUMENT,
               "pair.calibration: missing");

  const DrawnStereoScene blue = DrawStereoScene(SquareOutline(0.4), 1.3, kDrawnBlue, 6);
  // No registered object in the pair: an answer of none, not an error.
  ExpectStatus(Recognize(Wire(blue.pair), &resp), grpc::StatusCode::OK, "");
  EXPECT_EQ(resp.class_name(), "");
  ASSERT_GT(resp.candidates_size(), 0);
  EXPECT_FALSE(resp.candidates(0).measured());

  v1::StereoPair short_raw = Wire(TestPair().pair);
  v1::RawImage* raw = short_raw.mutable_left()->mutable_raw();
  raw->set_width(640);
  raw->set_height(480);
  raw->set_encoding("bgr8");
  raw->set_data(std::string(640 * 480 * 3 - 1, '\0'));
  ExpectStatus(Recognize(short_raw, &resp), grpc::StatusCode::INVALID_ARGUMENT,
               "pair.left.raw.data: 921599 bytes, expected 921600");

  v1::StereoPair garbage = Wire(TestPair().pair);
  garbage.mutable_right()->set_encoded("\x89PNG\r\n\x1a\n but not really");
  ExpectStatus(Recognize(garbage, &resp), grpc::StatusCode::INVALID_ARGUMENT, "pair.right.encoded");
  ExpectStatus(Recognize(v1::RecognizeStereoRequest(), &resp), grpc::StatusCode::INVALID_ARGUMENT,
               "pair: missing");

  v1::RecognizeStereoRequest unknown;
  *unknown.mutable_pair() = Wire(TestPair().pair);
  unknown.add_classes("nope");
  ExpectStatus(Recognize(unknown, &resp), grpc::StatusCode::NOT_FOUND, "nope");
  unknown.clear_classes();
  unknown.set_rule(static_cast<v1::StereoRule>(7));
  ExpectStatus(Recognize(unknown, &resp), grpc::StatusCode::INVALID_ARGUMENT, "rule");

  // A batch with one unmeasurable pair stores nothing.
  v1::StereoExample bad = MaskedExample(unrectified);
  ExpectStatus(Add("large", {MaskedExample(Large()), bad}, &added),
               grpc::StatusCode::INVALID_ARGUMENT, "examples[1]");
  v1::StereoExample mask_size = MaskedExample(Large());
  cv::Mat small_mask;
  cv::resize(Large().mask, small_mask, cv::Size(320, 240));
  GrayImageToProto(small_mask, mask_size.mutable_mask());
  ExpectStatus(Add("large", {MaskedExample(Large()), mask_size}, &added),
               grpc::StatusCode::INVALID_ARGUMENT, "examples[1].mask: 320x240");
  ExpectStatus(Add("", {MaskedExample(Large())}, &added), grpc::StatusCode::INVALID_ARGUMENT,
               "class_name");
  ExpectStatus(Add("nope", {MaskedExample(Large())}, &added), grpc::StatusCode::NOT_FOUND, "nope");
  ExpectStatus(Add("large", {}, &added), grpc::StatusCode::INVALID_ARGUMENT, "examples");
  EXPECT_EQ(GetClass("large").num_stereo_examples(), 1);

  // Still serving, with the stored class intact.
  grpc::Status s = Recognize(Wire(TestPair().pair), &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(resp.class_name(), "large");
}

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST_F(StereoE2eTest, CliAddsAndRecognises) {
  Start(TempStore("cli.db"));
  const std::filesystem::path dir = TempDir() / "cli";
  std::filesystem::create_directories(dir);
  auto file = [&](const std::string& name) { return (dir / name).string(); };
  cv::imwrite(file("train_left.png"), Large().pair.left);
  cv::imwrite(file("train_right.png"), Large().pair.right);
  cv::imwrite(file("train_mask.png"), Large().mask);
  cv::imwrite(file("test_left.png"), TestPair().pair.left);
  cv::imwrite(file("test_right.png"), TestPair().pair.right);
  cv::Mat half;
  cv::resize(TestPair().pair.right, half, cv::Size(320, 240));
  cv::imwrite(file("half_right.png"), half);
  WriteFile(file("rig.yml"), testing::OpenCvRigYaml(Large().pair.calibration));
  WriteFile(file("left.yaml"), testing::RosCameraInfoYaml(Large().pair.calibration, false));
  WriteFile(file("right.yaml"), testing::RosCameraInfoYaml(Large().pair.calibration, true));
  const std::string cli = "--server " + server_->address() + " ";
  auto run = [&](const std::string& args) {
    return testing::RunBuiltBinary("silhouette", cli + args, /*merge_stderr=*/true);
  };

  testing::BinaryRun r = run("class create mug");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run("stereo add --class mug --left " + file("train_left.png") + " --right " +
          file("train_right.png") + " --calibration " + file("rig.yml") + " --mask " +
          file("train_mask.png"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("added 1 stereo pairs to mug"), std::string::npos) << r.out;
  // A second pair marked by its box, with the ROS calibration.
  const cv::Rect box = cv::boundingRect(Large().mask);
  r = run("stereo add --class mug --left " + file("train_left.png") + " --right " +
          file("train_right.png") + " --ros-left " + file("left.yaml") + " --ros-right " +
          file("right.yaml") + " --box " + std::to_string(box.x) + "," + std::to_string(box.y) +
          "," + std::to_string(box.width) + "," + std::to_string(box.height));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run("class get mug");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("stereo: 2 pairs"), std::string::npos) << r.out;

  const std::string test_pair = "--left " + file("test_left.png") + " --right " +
                                file("test_right.png") + " --calibration " + file("rig.yml");
  const std::string annotated = file("annotated.png");
  r = run("stereo recognize " + test_pair + " --annotate " + annotated);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("answer: mug"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("errorP"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" yes"), std::string::npos) << r.out;
  const cv::Mat picture = cv::imread(annotated);
  ASSERT_EQ(picture.size(), cv::Size(1280, 480));
  cv::Mat plain;
  cv::hconcat(TestPair().pair.left, TestPair().pair.right, plain);
  cv::Mat diff;
  cv::absdiff(picture, plain, diff);
  cv::Mat1b any;
  cv::cvtColor(diff, any, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(any(cv::Rect(0, 30, 640, 450))), 500);   // outline, features
  EXPECT_GT(cv::countNonZero(any(cv::Rect(640, 30, 640, 450))), 50);  // right features

  r = run("--json stereo recognize " + test_pair + " --rule thesis");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"class_name\": \"mug\""), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"mask\""), std::string::npos) << r.out;

  r = run("stereo recognize --left " + file("test_left.png") + " --right " +
          file("half_right.png") + " --calibration " + file("rig.yml"));
  EXPECT_EQ(r.exit_code, 2 + static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT)) << r.out;
  EXPECT_NE(r.out.find("pair.right"), std::string::npos) << r.out;
  r = run("stereo recognize --left " + file("test_left.png") + " --right " +
          file("test_right.png"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("calibration"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace silhouette
