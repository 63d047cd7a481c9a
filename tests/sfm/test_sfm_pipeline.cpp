// Photographs to model on the built-in photo scene: rendered views with exactly known cameras go
// through every step (SIFT, matching, verification, mapping), and the recovered cameras must
// match the truth after a similarity alignment, the same for every thread count.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/sfm/camera_evaluation.hpp"
#include "cloudforge/sfm/sfm_output.hpp"
#include "cloudforge/sfm/sfm_pipeline.hpp"
#include "cloudforge/synth/photo_scene.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

TEST(SfmPhotoScene, RendersTexturedViews) {
  const PhotoSceneOptions o{.width = 160, .height = 120, .focal = 130, .views = 3};
  const auto poses = photo_scene_world_to_camera(o);
  ASSERT_EQ(poses.size(), 3u);
  const Image a = render_photo_scene(o, poses[0]);
  EXPECT_EQ(a.channels, 3u);
  // Textured: the pixels vary, and the same view renders the same bytes.
  std::size_t distinct = 0;
  for (std::size_t i = 3; i < a.data.size(); i += 3) distinct += a.data[i] != a.data[i - 3];
  EXPECT_GT(distinct, a.data.size() / 6);
  EXPECT_EQ(render_photo_scene(o, poses[0]).data, a.data);
  EXPECT_NE(render_photo_scene(o, poses[1]).data, a.data);
}

TEST(SfmPipeline, RecoversTheCamerasOfThePhotoScene) {
  test::TempDir dir;
  const PhotoSceneOptions scene{.views = 8};
  const std::vector<TrueCamera> truth = write_photo_scene_folder(dir.path().string(), scene);
  SfmOptions options;
  options.images.single_camera = true;
  const SfmRunResult r = reconstruct_images(dir.path().string(), options);
  ASSERT_EQ(r.models.size(), 1u);
  EXPECT_EQ(r.stats[0].registered_images, 8u);
  EXPECT_GT(r.stats[0].points, 500u);
  EXPECT_LT(r.stats[0].mean_reprojection_error, 1.0);
  const CameraComparison c = compare_cameras(r.models[0], truth);
  EXPECT_EQ(c.registered, 8u);
  // The views span about 9 m; SIFT on rendered texture is accurate to a fraction of a pixel.
  EXPECT_LT(c.max_centre_error, 0.05) << "median " << c.median_centre_error;
  EXPECT_LT(c.max_rotation_error_deg, 0.3);
  // A given calibration is kept (fx of the K.txt's pinhole camera).
  EXPECT_DOUBLE_EQ(r.models[0].cameras[0].params[0], scene.focal);

  test::TempDir out;
  write_sfm_outputs(out.path().string(), r);
  for (const char* f :
       {"cameras.txt", "images.txt", "points3D.txt", "points.ply", "cameras.ply", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out.path() / f)) << f;
  }
}

TEST(SfmPipeline, GivesTheSameModelForEveryThreadCount) {
  test::TempDir dir;
  const PhotoSceneOptions scene{.width = 480, .height = 360, .focal = 390, .views = 5};
  write_photo_scene_folder(dir.path().string(), scene);
  SfmOptions options;
  options.images.single_camera = true;
  const std::size_t before = thread_limit();
  set_thread_limit(1);
  const SfmRunResult one = reconstruct_images(dir.path().string(), options);
  set_thread_limit(2);
  const SfmRunResult two = reconstruct_images(dir.path().string(), options);
  set_thread_limit(before);
  ASSERT_EQ(one.models.size(), two.models.size());
  ASSERT_FALSE(one.models.empty());
  EXPECT_EQ(one.features, two.features);
  EXPECT_EQ(one.pairs_verified, two.pairs_verified);
  const auto& a = one.models[0];
  const auto& b = two.models[0];
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].registered, b.images[i].registered);
    EXPECT_EQ(a.images[i].pose.translation, b.images[i].pose.translation) << i;
  }
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].position, b.points[i].position) << i;
  }
}

TEST(SfmPipeline, ReportsAFolderWithoutImages) {
  test::TempDir dir;
  test::write_bytes(dir.file("notes.txt"), "no photographs here\n");
  EXPECT_THROW(reconstruct_images(dir.path().string()), IoError);
}

}  // namespace
}  // namespace cloudforge
