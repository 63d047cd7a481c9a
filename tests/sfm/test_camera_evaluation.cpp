// Camera errors against the truth: Strecha's files read strictly, and the similarity alignment
// recovers a known transform so that only the perturbed camera shows an error.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/sfm/camera_evaluation.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

constexpr const char* kCameraText =
    "2759.48 0 1520.69 \n0 2764.16 1006.81 \n0 0 1 \n0 0 0\n"
    "-0.0552 0.132982 0.98958 \n0.998433 0.0164966 0.0534769 \n"
    "-0.00921322 0.990981 -0.133684 \n-6.71999 -14.2551 0.279539 \n3072 2048\n";

SfmReconstruction ring_model(int n) {
  SfmReconstruction model;
  model.cameras.push_back({CameraModel::SimplePinhole, 640, 480, {500, 320, 240}});
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d centre(5 * std::cos(a), 5 * std::sin(a), 0.3 * i);
    // Looking at the origin: camera z towards -centre.
    const Eigen::Vector3d z = -centre.normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d world_to_camera;
    world_to_camera << x.transpose(), z.cross(x).transpose(), z.transpose();
    SfmImage image;
    image.name = "img" + std::to_string(i) + ".jpg";
    image.registered = true;
    image.pose.rotation = Eigen::Quaterniond(world_to_camera);
    image.pose.translation = -(world_to_camera * centre);
    model.images.push_back(image);
  }
  return model;
}

TEST(SfmCameraTruth, ReadsStrechaFilesWithTheirConvention) {
  test::TempDir dir;
  test::write_bytes(dir.file("0000.jpg.camera"), kCameraText);
  const TrueCamera c = read_strecha_camera(dir.file("0000.jpg.camera"));
  EXPECT_EQ(c.name, "0000.jpg");
  EXPECT_EQ(c.width, 3072u);
  EXPECT_EQ(c.height, 2048u);
  EXPECT_DOUBLE_EQ(c.intrinsics(0, 0), 2759.48);
  EXPECT_NEAR((c.pose.centre() - Eigen::Vector3d(-6.71999, -14.2551, 0.279539)).norm(), 0, 1e-9);
  // The third row of world_to_camera is the viewing direction: R's third column.
  const Eigen::Vector3d view = c.pose.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((view - Eigen::Vector3d(0.98958, 0.0534769, -0.133684)).norm(), 0, 1e-4);
}

TEST(SfmCameraTruth, NamesTheLineOfABadNumber) {
  test::TempDir dir;
  std::string text = kCameraText;
  text.replace(text.find("0.998433"), 8, "0.99x433");
  test::write_bytes(dir.file("bad.camera"), text);
  try {
    read_strecha_camera(dir.file("bad.camera"));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.camera:6:"), std::string::npos) << e.what();
  }
  test::write_bytes(dir.file("short.camera"), "1 0 0\n0 1 0\n");
  EXPECT_THROW(read_strecha_camera(dir.file("short.camera")), IoError);
  test::write_bytes(dir.file("norot.camera"),
                    "1 0 0\n0 1 0\n0 0 1\n0 0 0\n2 0 0\n0 1 0\n0 0 1\n0 0 0\n10 10\n");
  EXPECT_THROW(read_strecha_camera(dir.file("norot.camera")), IoError);
}

TEST(SfmCameraEvaluation, RecoversASimilarityAndMeasuresOnlyThePerturbedCamera) {
  const SfmReconstruction truth_model = ring_model(8);
  const std::vector<TrueCamera> truth = cameras_of(truth_model);
  // The model lives in another world: X_model = s R X_true + t.
  const double s = 0.37;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const Eigen::Vector3d t(10, -4, 2);
  SfmReconstruction model = truth_model;
  for (auto& image : model.images) {
    const Eigen::Vector3d c = s * r * image.pose.centre() + t;
    const Eigen::Matrix3d rot = image.pose.rotation.toRotationMatrix() * r.transpose();
    image.pose.rotation = Eigen::Quaterniond(rot);
    image.pose.translation = -(rot * c);
  }
  CameraComparison exact = compare_cameras(model, truth);
  EXPECT_EQ(exact.registered, 8u);
  EXPECT_NEAR(exact.alignment.scale, 1 / s, 1e-5);
  EXPECT_LT(exact.max_centre_error, 1e-4);
  EXPECT_LT(exact.max_rotation_error_deg, 1e-4);

  // One camera moved by 0.1 (model units, 0.27 true) and one unregistered.
  SfmImage& moved = model.images[3];
  const Eigen::Vector3d c = moved.pose.centre() + Eigen::Vector3d(0.1, 0, 0);
  moved.pose.translation = -(moved.pose.rotation * c);
  model.images[5].registered = false;
  const CameraComparison one = compare_cameras(model, truth);
  EXPECT_EQ(one.registered, 7u);
  EXPECT_FALSE(one.cameras[5].registered);
  EXPECT_GT(one.cameras[3].centre_error, 0.15);  // least squares spreads a little of it
  EXPECT_LT(one.cameras[3].centre_error, 0.28);
  EXPECT_NEAR(one.max_centre_error, one.cameras[3].centre_error, 1e-12);
  EXPECT_LT(one.median_centre_error, 0.08);
}

TEST(SfmCameraEvaluation, NeedsThreeNamedPairs) {
  SfmReconstruction model = ring_model(4);
  const std::vector<TrueCamera> truth = cameras_of(model);
  model.images[0].name = "other.jpg";
  model.images[1].registered = false;
  EXPECT_THROW(compare_cameras(model, truth), InvalidArgument);
}

TEST(SfmCameraTruth, ReadsTheHerzJesuTruth) {
  CLOUDFORGE_REQUIRE_DATA(first, "images/herzjesu-p8/gt_cameras/0000.jpg.camera");
  const auto folder = std::filesystem::path(first).parent_path().string();
  const std::vector<TrueCamera> cameras = read_strecha_cameras(folder);
  ASSERT_EQ(cameras.size(), 8u);
  EXPECT_EQ(cameras.front().name, "0000.jpg");
  EXPECT_EQ(cameras.back().name, "0007.jpg");
  // Neighbouring shots of the facade are a metre or two apart, all within 15 m.
  for (std::size_t i = 1; i < cameras.size(); ++i) {
    const double d = (cameras[i].pose.centre() - cameras[i - 1].pose.centre()).norm();
    EXPECT_GT(d, 0.3);
    EXPECT_LT(d, 15);
  }
}

}  // namespace
}  // namespace cloudforge
