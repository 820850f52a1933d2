#include "model_store/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace silhouette::internal {
namespace {

TEST(ValidationTest, Names) {
  struct Case {
    std::string name;
    bool ok;
  };
  const std::vector<Case> cases = {
      {"chair", true},
      {"office chair #2", true},
      {"Stuhl \xC3\xBC", true},  // U+00FC
      {"\xE2\x82\xAC", true},    // U+20AC
      {std::string(128, 'a'), true},
      {"", false},
      {std::string(129, 'a'), false},
      {"a\tb", false},
      {"a\nb", false},
      {std::string("a\0b", 3), false},
      {"\x7F", false},              // DEL
      {"\xC2\x85", false},          // U+0085, a C1 control
      {"\xC3", false},              // truncated
      {"\xC0\xAF", false},          // overlong
      {"\xED\xA0\x80", false},      // surrogate
      {"\xF4\x90\x80\x80", false},  // beyond U+10FFFF
      {"\xFF", false},
  };
  for (const Case& c : cases) {
    const Status s = ValidateName("class.name", c.name);
    EXPECT_EQ(s.ok(), c.ok) << "'" << c.name << "': " << s.ToString();
    if (!s.ok()) {
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
      EXPECT_EQ(s.message().rfind("class.name: ", 0), 0u) << s.message();
    }
  }
}

TEST(ValidationTest, Descriptions) {
  EXPECT_TRUE(ValidateDescription("").ok());
  EXPECT_TRUE(ValidateDescription("two lines\nof text").ok());
  EXPECT_FALSE(ValidateDescription(std::string(4097, 'x')).ok());
  EXPECT_FALSE(ValidateDescription(std::string("a\0b", 3)).ok());
  EXPECT_FALSE(ValidateDescription("\xC3").ok());
}

NewExample OneContour() {
  NewExample e;
  e.source = "scan";
  StoredContour c;
  c.points = {{0, 0}, {1, 0}, {1, 1}};
  c.features[DescriptorKind::kEigenCss] = Eigen::VectorXd::Ones(4);
  e.contours.push_back(c);
  return e;
}

TEST(ValidationTest, Examples) {
  EXPECT_TRUE(ValidateExamples({}).ok());
  EXPECT_TRUE(ValidateExamples({OneContour()}).ok());

  struct Case {
    const char* what;
    NewExample example;
    const char* field;
  };
  std::vector<Case> cases;
  cases.push_back({"no source", OneContour(), "examples[1].source"});
  cases.back().example.source = "";
  cases.push_back({"no points", OneContour(), "examples[1].contours[0].points"});
  cases.back().example.contours[0].points.clear();
  cases.push_back({"negative view", OneContour(), "examples[1].contours[0].view_index"});
  cases.back().example.contours[0].view_index = -1;
  cases.push_back({"NaN feature", OneContour(), "examples[1].contours[0].features[1]"});
  cases.back().example.contours[0].features[DescriptorKind::kEigenCss](2) =
      std::numeric_limits<double>::quiet_NaN();
  cases.push_back({"empty feature", OneContour(), "examples[1].contours[0].features[1]"});
  cases.back().example.contours[0].features[DescriptorKind::kEigenCss] = Eigen::VectorXd();
  cases.push_back({"unknown descriptor", OneContour(), "examples[1].contours[0].features[99]"});
  cases.back().example.contours[0].features[static_cast<DescriptorKind>(99)] =
      Eigen::VectorXd::Ones(2);

  for (const Case& c : cases) {
    const Status s = ValidateExamples({OneContour(), c.example});
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.what;
    EXPECT_EQ(s.message().rfind(c.field, 0), 0u) << c.what << ": " << s.message();
  }
}

TEST(ValidationTest, ModelWithoutDescriptors) {
  ClassModel model;
  model.class_id = 1;
  const Status s = ValidateModel(model);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("model.descriptors", 0), 0u) << s.message();
}

TEST(ValidationTest, KnownDescriptors) {
  EXPECT_TRUE(KnownDescriptor(static_cast<int64_t>(DescriptorKind::kEigenCss)));
  EXPECT_FALSE(KnownDescriptor(0));
  EXPECT_FALSE(KnownDescriptor(99));
}

}  // namespace
}  // namespace silhouette::internal
