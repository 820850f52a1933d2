#include "silhouette/detect/detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "silhouette/classify/class_trainer.h"
#include "silhouette/detect/example_labeller.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

using testing::FixtureScan;
using testing::MakeFixtureScan;

// A "box" class trained on the labelled contours of box 1 of WallFloorTwoBoxesScene
// (x 3..3.4, y -0.4..0.4), seen from the labeller's three views.
std::shared_ptr<const ClassModel> TrainBox(const Scan& scan, const Detector& detector) {
  const std::vector<uint8_t> marked =
      MarkPointsInBox(scan, Eigen::Vector3d(2.95, -0.45, -0.99), Eigen::Vector3d(3.45, 0.45, 0.25));
  Result<std::vector<LabelledContour>> labelled = ExampleLabeller({}).Label(scan, marked);
  EXPECT_TRUE(labelled.ok()) << labelled.status().ToString();
  if (!labelled.ok()) return nullptr;
  std::vector<FeatureVector> positives, negatives;
  for (const LabelledContour& lc : *labelled) {
    Result<FeatureVector> f =
        detector.descriptors().Compute(DescriptorKind::kGeometricHu, ToFloatPoints(lc.contour));
    if (f.ok()) (lc.positive ? positives : negatives).push_back(*f);
  }
  Result<DescriptorModel> dm =
      ClassTrainer({}).Train(DescriptorKind::kGeometricHu, positives, negatives);
  EXPECT_TRUE(dm.ok()) << dm.status().ToString() << " (" << positives.size() << " positives, "
                       << negatives.size() << " negatives)";
  if (!dm.ok()) return nullptr;
  auto model = std::make_shared<ClassModel>();
  model->class_id = 7;
  model->class_name = "box";
  model->version = 1;
  model->descriptors.push_back(std::move(dm).value());
  return model;
}

TEST(DetectorTest, FindsTheTrainedObjectAndMeasuresIt) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Detector detector(Detector::Params{});
  std::shared_ptr<const ClassModel> box = TrainBox(f.scan, detector);
  ASSERT_NE(box, nullptr);
  Result<Recognition> rec = detector.Run(f.scan, {box}, Detector::Options{});
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->views.size(), 1u);
  ASSERT_FALSE(rec->detections.empty());
  const Detection& best = rec->detections.front();
  EXPECT_EQ(best.class_name, "box");
  EXPECT_EQ(best.model_version, 1);
  EXPECT_GE(best.score - best.threshold, 0.0);
  EXPECT_GT(best.num_points, 0);
  // The centroid lies in box 1 (allowing for the points of its faces the scanner sees).
  EXPECT_NEAR(best.centroid_m.x(), 3.0, 0.25);
  EXPECT_NEAR(best.centroid_m.y(), 0.0, 0.45);
}

TEST(DetectorTest, WithoutModelsGivesContoursButNoDetections) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Detector detector(Detector::Params{});
  Detector::Options two_views;
  Eigen::Isometry3d side = Eigen::Isometry3d::Identity();
  side.translation() = Eigen::Vector3d(0, 1, 0);
  two_views.views.push_back(side);
  Result<Recognition> rec = detector.Run(f.scan, {}, two_views);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->views.size(), 2u);
  EXPECT_GT(rec->contours_considered, 0);
  EXPECT_TRUE(rec->detections.empty());
}

TEST(DetectorTest, OneDetectorServesConcurrentRunsWithTheSameAnswer) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Detector detector(Detector::Params{});
  std::shared_ptr<const ClassModel> box = TrainBox(f.scan, detector);
  ASSERT_NE(box, nullptr);
  Result<Recognition> a = Status::Internal("unset"), b = Status::Internal("unset");
  std::thread other([&] { b = detector.Run(f.scan, {box}, Detector::Options{}); });
  a = detector.Run(f.scan, {box}, Detector::Options{});
  other.join();
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->detections.size(), b->detections.size());
  for (size_t i = 0; i < a->detections.size(); ++i) {
    EXPECT_EQ(a->detections[i].score, b->detections[i].score);
    EXPECT_EQ(a->detections[i].contour_index, b->detections[i].contour_index);
  }
}

TEST(DetectorTest, BadOptionsAndParamsAreRefusedByName) {
  const FixtureScan f = MakeFixtureScan(testing::WallFloorTwoBoxesScene());
  const Detector detector(Detector::Params{});
  auto message = [&](const Detector& d, const Detector::Options& o) {
    Result<Recognition> r = d.Run(f.scan, {}, o);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    return r.status().message();
  };
  Detector::Options no_views;
  no_views.views.clear();
  EXPECT_EQ(message(detector, no_views).rfind("views", 0), 0u);
  Detector::Options nan_view;
  nan_view.views[0].translation().x() = NAN;
  EXPECT_EQ(message(detector, nan_view).rfind("views[0]", 0), 0u);
  Detector::Options nan_margin;
  nan_margin.min_margin = NAN;
  EXPECT_EQ(message(detector, nan_margin).rfind("min_margin", 0), 0u);
  Detector::Params bad;
  bad.descriptors.zernike.grid_size = 4;
  EXPECT_NE(message(Detector(bad), Detector::Options{}).find("zernike.grid_size"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
