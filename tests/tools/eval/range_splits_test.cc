// The fixed splits of the range evaluation (tools/eval/range_splits.h) and the scans the
// wild protocol generates (range_dataset.h): the mesh roles are disjoint and cover the
// catalogue's standing persons and clutter, the four seed streams never share a seed,
// and a wild scan has the conditions the protocol promises.
#include "tools/eval/range_splits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "tests/tools/eval/mesh_catalog_fixture.h"
#include "tools/eval/range_dataset.h"

namespace silhouette::eval {
namespace {

constexpr MeshRole kRoles[] = {MeshRole::kTrain, MeshRole::kDevTest, MeshRole::kTestTest};

using RangeSplitsTest = MeshCatalogTest;

TEST(RangeSplitNamesTest, ParseAndName) {
  EXPECT_EQ(ParseSplit("dev"), EvalSplit::kDev);
  EXPECT_EQ(ParseSplit("test"), EvalSplit::kTest);
  EXPECT_FALSE(ParseSplit("train").has_value());
  EXPECT_STREQ(SplitName(EvalSplit::kTest), "test");
  EXPECT_EQ(StreamRole(EvalSplit::kDev, true), MeshRole::kTrain);
  EXPECT_EQ(StreamRole(EvalSplit::kTest, true), MeshRole::kTrain);
  EXPECT_EQ(StreamRole(EvalSplit::kDev, false), MeshRole::kDevTest);
  EXPECT_EQ(StreamRole(EvalSplit::kTest, false), MeshRole::kTestTest);
}

TEST_F(RangeSplitsTest, PersonRolesAreDisjointAndHoldEveryStandingPerson) {
  std::set<std::string> all;
  size_t total = 0;
  for (MeshRole role : kRoles) {
    for (const std::string& id : PersonModels(role)) {
      ASSERT_NE(catalog_.Find(id), nullptr) << id;
      EXPECT_EQ(catalog_.Find(id)->class_name, "person");
      all.insert(id);
      ++total;
    }
  }
  EXPECT_EQ(all.size(), total);  // no person in two roles
  EXPECT_EQ(PersonModels(MeshRole::kTrain).size(), 7u);
  EXPECT_EQ(PersonModels(MeshRole::kDevTest).size(), 4u);
  EXPECT_EQ(PersonModels(MeshRole::kTestTest).size(), 4u);
  // Every standing person (taller than 1.5 m in the catalogue) is in a role; sitting and
  // lying ones are in none.
  for (const std::string& id : catalog_.ModelIds("person")) {
    const bool standing = catalog_.Find(id)->size_m.z() > 1.5;
    EXPECT_EQ(all.count(id) == 1, standing) << id;
  }
}

TEST_F(RangeSplitsTest, ClutterRolesAreDisjointPerClassAndCoverTheClass) {
  const std::vector<std::string> classes = {"chair", "table", "desk", "bookshelf", "door",
                                            "lamp",  "robot", "cup",  "bottle"};
  for (const std::string& cls : classes) {
    std::set<std::string> seen;
    size_t total = 0;
    for (MeshRole role : kRoles) {
      for (const std::string& id : ClutterModels(catalog_, {cls}, role)) {
        seen.insert(id);
        ++total;
      }
    }
    EXPECT_EQ(seen.size(), total) << cls;
    const std::vector<std::string> ids = catalog_.ModelIds(cls);
    EXPECT_EQ(seen, std::set<std::string>(ids.begin(), ids.end())) << cls;
    if (ids.size() >= 4) {
      for (MeshRole role : kRoles) {
        EXPECT_FALSE(ClutterModels(catalog_, {cls}, role).empty()) << cls << " " << RoleName(role);
      }
    }
  }
  // Counts the documentation gives (docs/EVALUATION_RANGE.md).
  EXPECT_EQ(ClutterModels(catalog_, {"chair"}, MeshRole::kTrain).size(), 8u);
  EXPECT_EQ(ClutterModels(catalog_, {"chair"}, MeshRole::kDevTest).size(), 4u);
  EXPECT_EQ(ClutterModels(catalog_, {"chair"}, MeshRole::kTestTest).size(), 3u);
  EXPECT_EQ(ClutterModels(catalog_, {"robot"}, MeshRole::kTrain).size(), 1u);
}

TEST(RangeSeedTest, TheFourStreamsNeverShareASeed) {
  std::set<uint64_t> seeds;
  int n = 0;
  for (EvalSplit split : {EvalSplit::kDev, EvalSplit::kTest}) {
    for (bool train : {true, false}) {
      for (int i = 0; i < 3000; ++i) {
        seeds.insert(StreamSeed(1, split, train, i));
        seeds.insert(StreamSeed(1, split, train, kDetectionScanOffset + i));
        n += 2;
      }
    }
  }
  EXPECT_EQ(seeds.size(), static_cast<size_t>(n));
  EXPECT_NE(StreamSeed(1, EvalSplit::kDev, true, 0), StreamSeed(2, EvalSplit::kDev, true, 0));
}

TEST_F(RangeSplitsTest, StreamsUseOnlyTheirRolesMeshes) {
  RangeSceneOptions options;
  options.points_per_line = 181;
  options.lines = 250;
  options.objects = 6;
  options.protocol = Protocol::kWild;  // carried objects too
  for (EvalSplit split : {EvalSplit::kDev, EvalSplit::kTest}) {
    options.split = split;
    for (bool train : {true, false}) {
      const MeshRole role = StreamRole(split, train);
      const std::vector<std::string>& persons = PersonModels(role);
      for (int i = 0; i < 4; ++i) {
        Result<RangeScan> scan = MakeRangeScan(catalog_, options, train, i, 1);
        ASSERT_TRUE(scan.ok()) << scan.status().ToString();
        EXPECT_NE(std::find(persons.begin(), persons.end(), scan->person_model), persons.end())
            << scan->person_model << " in a " << RoleName(role) << " scan";
      }
    }
  }
}

TEST_F(RangeSplitsTest, WildScansHaveTheProtocolsConditions) {
  RangeSceneOptions options;
  options.points_per_line = 181;
  options.lines = 250;
  options.objects = 6;
  options.protocol = Protocol::kWild;
  int ceilings = 0, short_persons = 0, carrying = 0, contact = 0, occluded = 0, tilted = 0;
  const int scans = 24;
  for (int i = 0; i < scans; ++i) {
    Result<RangeScan> scan = MakeRangeScan(catalog_, options, false, i, 3);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    // No pose given: identity; the true pose leans with the floor, up to 5 deg.
    EXPECT_TRUE(scan->scan.scan.pose.position.isZero());
    EXPECT_TRUE(scan->scan.scan.pose.orientation.isApprox(Eigen::Quaterniond::Identity()));
    EXPECT_LE(scan->floor_tilt_deg, 5.0 + 1e-9);
    const Eigen::Vector3d up = scan->true_pose.orientation * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(std::acos(std::min(1.0, up.z())) * 180 / M_PI, scan->floor_tilt_deg, 1e-6);
    EXPECT_LE(scan->occluded_fraction, 0.5);
    EXPECT_GE(scan->person_height_m, 1.0 - 1e-9);
    ceilings += scan->has_ceiling;
    short_persons += scan->person_height_m <= 1.5 + 1e-9;
    carrying += scan->carrying;
    contact += scan->in_contact;
    occluded += scan->occluded_fraction > 0.05;
    tilted += scan->floor_tilt_deg > 1.0;
  }
  EXPECT_GT(ceilings, 0);
  EXPECT_LT(ceilings, scans);
  EXPECT_GT(short_persons, 0);
  EXPECT_GT(carrying, 0);
  EXPECT_GT(contact, 0);
  EXPECT_GT(occluded, 0);
  EXPECT_GT(tilted, 0);

  // The paper protocol keeps its pose, a ceiling, an unoccluded full-size person.
  options.protocol = Protocol::kPaper;
  Result<RangeScan> paper = MakeRangeScan(catalog_, options, false, 0, 3);
  ASSERT_TRUE(paper.ok());
  EXPECT_NEAR(paper->scan.scan.pose.position.z(), 0.5, 1e-12);
  EXPECT_TRUE(paper->has_ceiling);
  EXPECT_FALSE(paper->carrying || paper->in_contact);
  EXPECT_GT(paper->person_height_m, 1.5);
  EXPECT_EQ(paper->floor_tilt_deg, 0);
}

}  // namespace
}  // namespace silhouette::eval
