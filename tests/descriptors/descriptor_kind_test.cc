#include "silhouette/descriptors/descriptor_kind.h"

#include <gtest/gtest.h>

#include "silhouette/descriptors/contour_descriptors.h"
#include "tests/descriptors/test_shapes.h"

namespace silhouette {
namespace {

TEST(DescriptorKindTest, NamesRoundTripAndValuesAreStable) {
  EXPECT_EQ(static_cast<int>(DescriptorKind::kEigenCss), 1);  // stored: never renumber
  EXPECT_EQ(DescriptorName(DescriptorKind::kEigenCss), "eigen_css");
  for (DescriptorKind k : AllDescriptors()) EXPECT_EQ(DescriptorFromName(DescriptorName(k)), k);
  EXPECT_EQ(AllDescriptors(), std::vector<DescriptorKind>{DescriptorKind::kEigenCss});
  EXPECT_FALSE(DescriptorFromName("zernike").has_value());
  EXPECT_FALSE(DescriptorFromName("").has_value());
  EXPECT_FALSE(DescriptorFromName("Eigen_CSS").has_value());
}

TEST(ContourDescriptorsTest, DispatchesToTheDescriptor) {
  ContourDescriptors::Params p;
  p.eigen_css.samples = 80;
  ASSERT_TRUE(p.Validate().ok());
  ContourDescriptors all(p);
  const std::vector<cv::Point2f> c = testing::Star(5, 0.3, 300);
  Result<FeatureVector> x = all.Compute(DescriptorKind::kEigenCss, c);
  ASSERT_TRUE(x.ok()) << x.status().ToString();
  EXPECT_EQ(*x, *EigenCssDescriptor(p.eigen_css).Compute(c));
  EXPECT_EQ(x->size(), 180);

  Result<FeatureVector> bad = all.Compute(DescriptorKind::kEigenCss, {{0, 0}, {1, 1}});
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("eigen_css"), std::string::npos);
  EXPECT_EQ(all.Compute(static_cast<DescriptorKind>(4), c).status().code(),
            StatusCode::kUnimplemented);

  p.eigen_css.levels = -3;
  EXPECT_EQ(p.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ContourDescriptors(p).Compute(DescriptorKind::kEigenCss, c).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
