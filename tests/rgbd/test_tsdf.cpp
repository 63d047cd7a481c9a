// TSDF fusion against analytic ground truth: float depth renders of a sphere (ray-cast with the
// pinhole model) from known poses all around it, fused and meshed.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"
#include "rgbd/sphere_scene.hpp"

using namespace cloudforge;

namespace {

using namespace cloudforge::test;

double area(const TriangleMesh& mesh) {
  double sum = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(),
                          b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    sum += 0.5 * (b - a).cross(c - a).norm();
  }
  return sum;
}

}  // namespace

TEST(TsdfVolume, SphereFromAllAroundIsAccurateClosedAndOutward) {
  const TsdfOptions options = sphere_options();
  const TsdfVolume volume = fused_sphere(options);
  const TriangleMesh mesh = volume.extract_mesh();
  ASSERT_FALSE(mesh.empty());
  ASSERT_NO_THROW(mesh.validate());
  double worst = 0, squares = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const double e = (v.cast<double>() - kCentre).norm() - kRadius;
    worst = std::max(worst, std::abs(e));
    squares += e * e;
  }
  EXPECT_LE(worst, 0.5 * options.voxel_length + 0.001);
  EXPECT_LE(std::sqrt(squares / double(mesh.vertices.size())), 0.2 * options.voxel_length);
  // Marching the exact distance on this lattice gives the area within 0.1%; the projective
  // TSDF (each view's d - z, averaged) is rough at the millimetre scale, which adds ~4%.
  const double true_area = 4 * std::numbers::pi * kRadius * kRadius;
  EXPECT_NEAR(area(mesh), true_area, 0.06 * true_area);
  // Closed: every edge between exactly two faces, once each way (consistent orientation).
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const Triangle& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  std::size_t bad = 0;
  for (const auto& [edge, count] : directed) {
    if (count != 1 || directed.count({edge.second, edge.first}) != 1) ++bad;
  }
  EXPECT_EQ(bad, 0u) << "edges without exactly one opposite twin";
  std::size_t inward = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(),
                          b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    if ((b - a).cross(c - a).dot((a + b + c) / 3 - kCentre) <= 0) ++inward;
  }
  EXPECT_EQ(inward, 0u) << "faces must face away from the sphere's centre";
  ASSERT_EQ(mesh.vertex_colors.size(), mesh.vertices.size());
  for (const Rgb8& c : mesh.vertex_colors) ASSERT_EQ(c, kColour);
}

TEST(TsdfVolume, PointsLieOnTheSphereAndBlocksStayNearIt) {
  const TsdfOptions options = sphere_options();
  const TsdfVolume volume = fused_sphere(options);
  const PointCloud points = volume.extract_points();
  ASSERT_GT(points.size(), 1000u);
  ASSERT_EQ(points.colors.size(), points.size());
  for (const Eigen::Vector3f& p : points.points) {
    ASSERT_LE(std::abs((p.cast<double>() - kCentre).norm() - kRadius),
              0.5 * options.voxel_length + 0.001);
  }
  // Only blocks within sdf_trunc (+ a block diagonal) of the surface are allocated: far fewer
  // than the dense grid around the sphere.
  const double block = options.voxel_length * TsdfVolume::kBlockSide;
  const double shell =
      4 * std::numbers::pi * kRadius * kRadius * (2 * options.sdf_trunc + 2 * std::sqrt(3) * block);
  EXPECT_LE(double(volume.block_count()), shell / (block * block * block));
  EXPECT_GE(volume.memory_bytes(), volume.block_count() * 512 * 11);
}

TEST(TsdfVolume, SameMeshWhateverTheThreadCount) {
  set_thread_limit(1);
  const TriangleMesh one = fused_sphere(sphere_options()).extract_mesh();
  set_thread_limit(0);
  const TriangleMesh all = fused_sphere(sphere_options()).extract_mesh();
  EXPECT_TRUE(one.identical_to(all));
}

TEST(TsdfVolume, EmptyVolumeExtractsNothing) {
  const TsdfVolume volume;
  EXPECT_EQ(volume.block_count(), 0u);
  EXPECT_TRUE(volume.extract_mesh().empty());
  EXPECT_TRUE(volume.extract_mesh().triangles.empty());
  EXPECT_TRUE(volume.extract_points().empty());
}

TEST(TsdfVolume, FrameWithoutValidDepthAllocatesNothing) {
  TsdfOptions options = sphere_options();
  options.with_color = false;
  TsdfVolume volume(options);
  const PinholeIntrinsics k = camera_intrinsics();
  volume.integrate(Image::make(k.width, k.height, 1, PixelType::UInt16), nullptr, k,
                   Eigen::Isometry3d::Identity());
  EXPECT_EQ(volume.block_count(), 0u);
  EXPECT_TRUE(volume.extract_mesh().empty());
}

namespace {

std::string option_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.option();
  }
  return "(no throw)";
}

}  // namespace

TEST(TsdfVolume, BadOptionsAndFramesNameTheArgument) {
  EXPECT_EQ(option_of([] { TsdfVolume v({.voxel_length = 0}); }), "voxel_length");
  EXPECT_EQ(option_of([] { TsdfVolume v({.voxel_length = -1}); }), "voxel_length");
  EXPECT_EQ(option_of([] { TsdfVolume v({.voxel_length = NAN}); }), "voxel_length");
  EXPECT_EQ(option_of([] { TsdfVolume v({.voxel_length = 0.02, .sdf_trunc = 0.01}); }),
            "sdf_trunc");
  EXPECT_EQ(option_of([] { TsdfVolume v({.depth_scale = 0.0}); }), "depth_scale");
  EXPECT_EQ(option_of([] { TsdfVolume v({.max_depth = -1}); }), "max_depth");

  const PinholeIntrinsics k = camera_intrinsics();
  const Eigen::Isometry3d pose = look_at(Eigen::Vector3d(0, 0, -1));
  TsdfVolume volume(sphere_options());
  const Image depth = render_sphere(k, pose), colour = flat_colour(k);
  const Image small = Image::make(k.width / 2, k.height / 2, 1, PixelType::Float32);
  EXPECT_EQ(option_of([&] { volume.integrate(small, nullptr, k, pose); }), "intrinsics");
  EXPECT_EQ(option_of([&] { volume.integrate(depth, &colour, k, pose); }), "(no throw)");
  EXPECT_EQ(option_of([&] { volume.integrate(depth, nullptr, k, pose); }), "colour");
  const Image small_colour = flat_colour({.width = 10, .height = 10});
  EXPECT_EQ(option_of([&] { volume.integrate(depth, &small_colour, k, pose); }), "colour");
  EXPECT_EQ(option_of([&] { volume.integrate(Image{}, &colour, k, pose); }), "depth");
  EXPECT_EQ(option_of([&] { volume.integrate(colour, &colour, k, pose); }), "depth");
  Eigen::Isometry3d scaled = pose;
  scaled.linear() *= 2;
  EXPECT_EQ(option_of([&] { volume.integrate(depth, &colour, k, scaled); }), "camera_to_world");
  Eigen::Isometry3d far_away = pose;
  far_away.translation().x() = 1e9;
  EXPECT_EQ(option_of([&] { volume.integrate(depth, &colour, k, far_away); }), "camera_to_world");
  PinholeIntrinsics distorted = k;
  distorted.k1 = 0.1;
  EXPECT_EQ(option_of([&] { volume.integrate(depth, &colour, distorted, pose); }), "intrinsics");
}

TEST(TsdfVolume, WithoutColourTheSameGeometryAndNoColours) {
  TsdfOptions options = sphere_options();
  options.with_color = false;
  TsdfVolume grey(options);
  const PinholeIntrinsics k = camera_intrinsics();
  for (const Eigen::Isometry3d& pose : views_around()) {
    grey.integrate(render_sphere(k, pose), nullptr, k, pose);
  }
  const TriangleMesh plain = grey.extract_mesh();
  TriangleMesh coloured = fused_sphere(sphere_options()).extract_mesh();
  EXPECT_TRUE(plain.vertex_colors.empty());
  EXPECT_TRUE(grey.extract_points().colors.empty());
  coloured.vertex_colors.clear();
  EXPECT_TRUE(plain.identical_to(coloured));
  EXPECT_LT(grey.memory_bytes(), fused_sphere(sphere_options()).memory_bytes());
}

TEST(TsdfVolume, AllocationFromEveryFourthPixelMissesAlmostNothing) {
  TsdfOptions strided = sphere_options();
  strided.allocation_stride = 4;
  const TsdfVolume every = fused_sphere(sphere_options());
  const TsdfVolume fourth = fused_sphere(strided);
  EXPECT_LT(fourth.block_count(), every.block_count() + 1);
  EXPECT_GT(double(fourth.block_count()), 0.95 * double(every.block_count()));
  const TriangleMesh mesh = fourth.extract_mesh();
  EXPECT_NEAR(area(mesh), area(every.extract_mesh()), 0.02 * area(every.extract_mesh()));
  strided.allocation_stride = 0;
  EXPECT_THROW(TsdfVolume{strided}, InvalidArgument);
}

TEST(TsdfVolume, AFrameBeyondTheMemoryLimitIsRefusedBeforeAllocating) {
  TsdfOptions o = sphere_options();
  o.max_memory_bytes = 64 * 4096;  // 64 blocks without colour
  TsdfVolume volume(o);
  const PinholeIntrinsics k = camera_intrinsics();
  const Image colour = flat_colour(k);
  try {
    volume.integrate(render_sphere(k, views_around()[0]), &colour, k, views_around()[0]);
    ADD_FAILURE() << "not refused";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "max_memory_bytes");
  }
  EXPECT_EQ(volume.block_count(), 0u);
}
