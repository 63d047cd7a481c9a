// Core types: cloud selection and validation, transforms, concatenation, images, cameras.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/transform.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(PointCloudType, SelectKeepsEveryArrayInOrder) {
  const PointCloud c = test::random_cloud(50, 1);
  const std::size_t idx[] = {7, 3, 49};
  const PointCloud s = c.select(idx);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.points[1], c.points[3]);
  EXPECT_EQ(s.normals[2], c.normals[49]);
  EXPECT_EQ(s.colors[0], c.colors[7]);
  EXPECT_EQ(s.intensity[1], c.intensity[3]);
  EXPECT_EQ(s.extra.find("hist")->get(2, 1), c.extra.find("hist")->get(49, 1));
  EXPECT_FALSE(s.is_organized());
}

TEST(PointCloudType, ValidateCatchesMismatchedArraysAndLayout) {
  PointCloud c = test::random_cloud(10, 2);
  EXPECT_NO_THROW(c.validate());
  c.colors.pop_back();
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = test::random_cloud(10, 2, false);
  c.width = 3;
  c.height = 4;
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(Transforms, RigidMovesPointsRotatesNormalsAndPose) {
  PointCloud c = test::random_cloud(20, 3);
  const PointCloud before = c;
  RigidTransform t = RigidTransform::Identity();
  t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(1, -2, 0.5);
  transform_in_place(c, t);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d expected = t * before.points[i].cast<double>();
    EXPECT_LT((c.points[i].cast<double>() - expected).norm(), 1e-5);
    EXPECT_NEAR(c.normals[i].norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(c.normals[i].dot((t.linear().cast<float>() * before.normals[i])), 1.0f, 1e-5f);
  }
  EXPECT_TRUE(c.sensor_pose.matrix().isApprox(t.cast<float>().matrix(), 1e-6f));
}

TEST(Transforms, SimilarityInverseUndoesIt) {
  SimilarityTransform s;
  s.scale = 2.5;
  s.rotation = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.translation = Eigen::Vector3d(3, 4, 5);
  const Eigen::Vector3d x(0.3, -0.2, 9);
  EXPECT_LT((s.inverse().apply(s.apply(x)) - x).norm(), 1e-12);
  const Eigen::Vector3d via_matrix = (s.matrix() * x.homogeneous()).head<3>();
  EXPECT_TRUE(via_matrix.isApprox(s.apply(x), 1e-12));
}

TEST(Concatenate, KeepsArraysEveryInputHas) {
  PointCloud a = test::random_cloud(5, 4), b = test::random_cloud(7, 5);
  b.colors.clear();
  b.extra.remove("label");
  const PointCloud* both[] = {&a, &b};
  const PointCloud c = concatenate(both);
  ASSERT_EQ(c.size(), 12u);
  EXPECT_EQ(c.points[5], b.points[0]);
  EXPECT_TRUE(c.has_normals());
  EXPECT_FALSE(c.has_colors());
  EXPECT_FALSE(c.extra.contains("label"));
  ASSERT_TRUE(c.extra.contains("curvature"));
  EXPECT_EQ(c.extra.find("curvature")->get(6), b.extra.find("curvature")->get(1));
  EXPECT_NO_THROW(c.validate());
}

TEST(ImageType, ShapesAndTypedAccess) {
  Image img = Image::make(4, 3, 2, PixelType::UInt16);
  EXPECT_EQ(img.data.size(), 4u * 3 * 2 * 2);
  img.at<std::uint16_t>(3, 2, 1) = 65535;
  EXPECT_EQ(img.at<std::uint16_t>(3, 2, 1), 65535);
  EXPECT_THROW(Image::make(2, 2, 5, PixelType::UInt8), InvalidArgument);
}

TEST(Camera, ProjectUnprojectRoundTrip) {
  PinholeIntrinsics k{640, 480, 525, 525, 319.5, 239.5};
  const Eigen::Vector3d p = k.unproject(100.25, 400.5, 2.0);
  const Eigen::Vector2d uv = k.project(p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-9);
  EXPECT_NEAR(uv.y(), 400.5, 1e-9);
  PinholeIntrinsics bad;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}
