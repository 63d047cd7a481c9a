#include "cloudforge/sfm/camera_models.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace cloudforge {
namespace {

SfmCamera camera_with(CameraModel model, std::vector<double> params) {
  SfmCamera c;
  c.model = model;
  c.width = 100;
  c.height = 80;
  c.params = std::move(params);
  return c;
}

TEST(SfmCameraModels, ParameterCountsAndIndices) {
  EXPECT_EQ(camera_num_params(CameraModel::SimplePinhole), 3u);
  EXPECT_EQ(camera_num_params(CameraModel::Pinhole), 4u);
  EXPECT_EQ(camera_num_params(CameraModel::SimpleRadial), 4u);
  EXPECT_EQ(camera_num_params(CameraModel::Radial), 5u);
  EXPECT_EQ(camera_num_params(CameraModel::OpenCV), 8u);
  EXPECT_EQ(camera_distortion_indices(CameraModel::OpenCV).size(), 4u);
  EXPECT_EQ(camera_distortion_indices(CameraModel::Pinhole).size(), 0u);
  EXPECT_EQ(camera_principal_point_indices(CameraModel::Pinhole)[0], 2);
  EXPECT_EQ(camera_focal_indices(CameraModel::Radial).size(), 1u);
}

TEST(SfmCameraModels, FromFocalGuess) {
  for (CameraModel m : {CameraModel::SimplePinhole, CameraModel::Pinhole, CameraModel::SimpleRadial,
                        CameraModel::Radial, CameraModel::OpenCV}) {
    const SfmCamera c = make_camera(m, 2400, 3072, 2048);
    ASSERT_EQ(c.params.size(), camera_num_params(m));
    EXPECT_EQ(camera_focal(c), Eigen::Vector2d(2400, 2400));
    EXPECT_EQ(camera_principal_point(c), Eigen::Vector2d(1536, 1024));
    for (int i : camera_distortion_indices(m)) EXPECT_EQ(c.params[static_cast<std::size_t>(i)], 0);
    EXPECT_NO_THROW(validate_camera(c));
    EXPECT_TRUE(camera_plausible(c));
    // The principal point projects the optical axis.
    const Eigen::Vector2d axis = camera_project(c, Eigen::Vector3d(0, 0, 3));
    EXPECT_NEAR(axis.x(), 1536, 1e-12);
    EXPECT_NEAR(axis.y(), 1024, 1e-12);
  }
  EXPECT_EQ(test::invalid_option_of([] { make_camera(CameraModel::Pinhole, 0, 10, 10); }), "focal");
  EXPECT_EQ(test::invalid_option_of([] { make_camera(CameraModel::Pinhole, 10, 0, 10); }),
            "camera");
}

TEST(SfmCameraModels, DistortionMatchesHandComputedValues) {
  // u = 0.2, v = -0.1, r2 = 0.05.
  const Eigen::Vector3d x(0.4, -0.2, 2);
  const Eigen::Vector2d sr =
      camera_project(camera_with(CameraModel::SimpleRadial, {100, 50, 40, 0.1}), x);
  EXPECT_NEAR(sr.x(), 70.1, 1e-12);  // 100 * 0.2 * (1 + 0.1 * 0.05) + 50
  EXPECT_NEAR(sr.y(), 29.95, 1e-12);
  const Eigen::Vector2d r =
      camera_project(camera_with(CameraModel::Radial, {100, 50, 40, 0.1, 0.01}), x);
  EXPECT_NEAR(r.x(), 50 + 100 * 0.2 * 1.005025, 1e-12);
  EXPECT_NEAR(r.y(), 40 - 100 * 0.1 * 1.005025, 1e-12);
  const Eigen::Vector2d cv = camera_project(
      camera_with(CameraModel::OpenCV, {100, 110, 50, 40, 0.1, 0.01, 0.001, 0.002}), x);
  EXPECT_NEAR(cv.x(), 70.1225, 1e-12);
  EXPECT_NEAR(cv.y(), 28.943625, 1e-12);
  const Eigen::Vector2d ph =
      camera_project(camera_with(CameraModel::Pinhole, {100, 110, 50, 40}), x);
  EXPECT_NEAR(ph.x(), 70, 1e-12);
  EXPECT_NEAR(ph.y(), 29, 1e-12);
}

TEST(SfmCameraModels, UnprojectInvertsProject) {
  const std::vector<SfmCamera> cameras = {
      camera_with(CameraModel::SimplePinhole, {120, 50, 40}),
      camera_with(CameraModel::Pinhole, {120, 130, 51, 39}),
      camera_with(CameraModel::SimpleRadial, {120, 50, 40, -0.2}),
      camera_with(CameraModel::Radial, {120, 50, 40, -0.15, 0.05}),
      camera_with(CameraModel::OpenCV, {120, 125, 50, 40, -0.2, 0.04, 0.002, -0.001})};
  for (const SfmCamera& c : cameras) {
    for (double u = -0.4; u <= 0.41; u += 0.1) {
      for (double v = -0.3; v <= 0.31; v += 0.1) {
        const Eigen::Vector3d x(u * 3, v * 3, 3);
        const Eigen::Vector2d px = camera_project(c, x);
        const Eigen::Vector2d q = camera_pixel_to_normalized(c, px);
        EXPECT_NEAR(q.x(), u, 1e-10);
        EXPECT_NEAR(q.y(), v, 1e-10);
        EXPECT_LT((camera_pixel_to_ray(c, px) - x.normalized()).norm(), 1e-10);
      }
    }
  }
}

TEST(SfmCameraModels, ValidationNamesTheProblem) {
  EXPECT_EQ(test::invalid_option_of([] {
              validate_camera(camera_with(CameraModel::OpenCV, {1, 2, 3}));
            }),
            "camera");
  EXPECT_EQ(test::invalid_option_of([] {
              validate_camera(camera_with(CameraModel::SimplePinhole, {-1, 2, 3}));
            }),
            "camera");
  EXPECT_EQ(test::invalid_option_of([] {
              validate_camera(camera_with(CameraModel::SimplePinhole, {1, NAN, 3}));
            }),
            "camera");
  EXPECT_FALSE(camera_plausible(camera_with(CameraModel::SimpleRadial, {5, 50, 40, 0})));
  EXPECT_FALSE(camera_plausible(camera_with(CameraModel::SimpleRadial, {100, 500, 40, 0})));
  EXPECT_FALSE(camera_plausible(camera_with(CameraModel::SimpleRadial, {100, 50, 40, 3})));
}

}  // namespace
}  // namespace cloudforge
