// Depth + colour to organized clouds: analytic planes, truncation, colour at the same pixel and
// at the projected pixel of a second camera, the way back to a depth image, bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

const PinholeIntrinsics kCamera{
    .width = 40, .height = 30, .fx = 50, .fy = 55, .cx = 19.5, .cy = 15};

// A fronto-parallel plane at `mm` millimetres, with holes (0) on the diagonal.
Image plane_depth(std::uint16_t mm) {
  Image depth = Image::make(40, 30, 1, PixelType::UInt16);
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) depth.at<std::uint16_t>(u, v) = u == v ? 0 : mm;
  }
  return depth;
}

// Colour that encodes its own pixel: r = u, g = v, b = 7.
Image coordinate_colour(std::uint32_t w, std::uint32_t h) {
  Image colour = Image::make(w, h, 3, PixelType::UInt8);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      colour.at<std::uint8_t>(u, v, 0) = static_cast<std::uint8_t>(u);
      colour.at<std::uint8_t>(u, v, 1) = static_cast<std::uint8_t>(v);
      colour.at<std::uint8_t>(u, v, 2) = 7;
    }
  }
  return colour;
}

}  // namespace

TEST(RgbdToCloud, PlaneUnprojectsExactlyWithNaNHoles) {
  const PointCloud cloud = rgbd_to_cloud(plane_depth(2000), nullptr, kCamera);
  ASSERT_EQ(cloud.width, 40u);
  ASSERT_EQ(cloud.height, 30u);
  ASSERT_EQ(cloud.size(), 1200u);
  EXPECT_FALSE(cloud.has_colors());
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) {
      const Eigen::Vector3f& p = cloud.points[v * 40 + u];
      if (u == v) {
        EXPECT_TRUE(std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z()));
        continue;
      }
      EXPECT_FLOAT_EQ(p.z(), 2.0f);
      EXPECT_NEAR(p.x(), (u - 19.5) * 2.0 / 50, 1e-6);
      EXPECT_NEAR(p.y(), (v - 15.0) * 2.0 / 55, 1e-6);
    }
  }
}

TEST(RgbdToCloud, DepthScaleTruncationAndFloatDepth) {
  Image depth = plane_depth(2000);
  depth.at<std::uint16_t>(5, 0) = 3000;
  const PointCloud truncated = rgbd_to_cloud(depth, nullptr, kCamera, {.max_depth = 2.5});
  EXPECT_TRUE(std::isnan(truncated.points[5].z()));
  EXPECT_FLOAT_EQ(truncated.points[6].z(), 2.0f);
  const PointCloud scaled = rgbd_to_cloud(depth, nullptr, kCamera, {.depth_scale = 0.0002});
  EXPECT_FLOAT_EQ(scaled.points[6].z(), 0.4f);

  Image metres = Image::make(40, 30, 1, PixelType::Float32);
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) metres.at<float>(u, v) = 1.25f;
  }
  metres.at<float>(1, 0) = std::nanf("");
  metres.at<float>(2, 0) = -1.0f;
  metres.at<float>(3, 0) = INFINITY;
  const PointCloud cloud = rgbd_to_cloud(metres, nullptr, kCamera);  // float: metres, scale 1
  EXPECT_FLOAT_EQ(cloud.points[0].z(), 1.25f);
  for (int i : {1, 2, 3}) EXPECT_TRUE(std::isnan(cloud.points[i].z())) << i;
}

TEST(RgbdToCloud, ColourAtTheSamePixelIncludingInvalidPoints) {
  const Image colour = coordinate_colour(40, 30);
  const PointCloud cloud = rgbd_to_cloud(plane_depth(1500), &colour, kCamera);
  ASSERT_TRUE(cloud.has_colors());
  EXPECT_EQ(cloud.colors[3 * 40 + 9], (Rgb8{9, 3, 7}));
  EXPECT_EQ(cloud.colors[4 * 40 + 4], (Rgb8{4, 4, 7}));  // a hole keeps its pixel's colour (PCL)
  Image grey16 = Image::make(40, 30, 1, PixelType::UInt16);
  grey16.at<std::uint16_t>(1, 0) = 65535;
  const PointCloud g = rgbd_to_cloud(plane_depth(1500), &grey16, kCamera);
  EXPECT_EQ(g.colors[1], (Rgb8{255, 255, 255}));
}

TEST(RgbdToCloud, ColourSampledAtTheProjectedPixelOfASecondCamera) {
  // The colour camera sits 0.1 m to the right of the depth camera, with twice the resolution.
  const PinholeIntrinsics colour_k{
      .width = 80, .height = 60, .fx = 100, .fy = 110, .cx = 39.5, .cy = 30};
  Eigen::Matrix4d depth_to_colour = Eigen::Matrix4d::Identity();
  depth_to_colour(0, 3) = -0.1;  // a point's x in the colour frame is 0.1 m smaller
  const Image colour = coordinate_colour(80, 60);
  const Image depth = plane_depth(1000);
  const PointCloud cloud = rgbd_to_cloud(
      depth, &colour, kCamera, {.colour_intrinsics = colour_k, .depth_to_colour = depth_to_colour});
  std::size_t checked = 0, outside = 0;
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) {
      const std::size_t i = v * 40 + u;
      const Eigen::Vector3f& p = cloud.points[i];
      if (!std::isfinite(p.z())) {
        EXPECT_EQ(cloud.colors[i], Rgb8{}) << "an invalid point is black";
        continue;
      }
      // Analytic: at z = 1, colour pixel = fx * (x - 0.1) + cx, fy * y + cy, nearest.
      const double cu = std::floor(100 * (p.x() - 0.1) / p.z() + 39.5 + 0.5);
      const double cv = std::floor(110 * p.y() / p.z() + 30 + 0.5);
      if (cu < 0 || cu >= 80 || cv < 0 || cv >= 60) {
        EXPECT_EQ(cloud.colors[i], Rgb8{});
        ++outside;
        continue;
      }
      EXPECT_EQ(cloud.colors[i],
                (Rgb8{static_cast<std::uint8_t>(cu), static_cast<std::uint8_t>(cv), 7}))
          << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(outside, 0u);  // the baseline pushes the left columns out of the colour image
}

TEST(RgbdToCloud, SameBitsWhateverTheThreadCount) {
  const Image colour = coordinate_colour(80, 60);
  const PinholeIntrinsics colour_k{
      .width = 80, .height = 60, .fx = 100, .fy = 100, .cx = 40, .cy = 30};
  const RgbdOptions options{.max_depth = 3, .colour_intrinsics = colour_k};
  set_thread_limit(1);
  const PointCloud one = rgbd_to_cloud(plane_depth(1234), &colour, kCamera, options);
  set_thread_limit(0);
  const PointCloud all = rgbd_to_cloud(plane_depth(1234), &colour, kCamera, options);
  EXPECT_TRUE(one.identical_to(all));
}

TEST(RgbdToCloud, DepthImageRoundTrip) {
  Image depth = plane_depth(0);
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) {
      depth.at<std::uint16_t>(u, v) = static_cast<std::uint16_t>((u * 977 + v * 613) % 65536);
    }
  }
  const PointCloud cloud = rgbd_to_cloud(depth, nullptr, kCamera);
  const Image back = cloud_to_depth_image(cloud);
  EXPECT_TRUE(back.data == depth.data);

  // Float metres; and a sensor pose: z is measured in the sensor frame.
  const Image metres = cloud_to_depth_image(cloud, {.type = PixelType::Float32});
  EXPECT_FLOAT_EQ(metres.at<float>(7, 3), cloud.points[3 * 40 + 7].z());
  PointCloud moved = cloud;
  moved.sensor_pose =
      Eigen::Translation3f(1, 2, 3) * Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitY());
  for (auto& p : moved.points) p = moved.sensor_pose * p;
  EXPECT_TRUE(cloud_to_depth_image(moved).data == depth.data);

  // Beyond 65535 units, behind the camera or NaN: 0.
  PointCloud far = cloud;
  far.points[0].z() = 70.0f;
  far.points[1].z() = -1.0f;
  const Image f = cloud_to_depth_image(far);
  EXPECT_EQ(f.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(f.at<std::uint16_t>(1, 0), 0);
  EXPECT_EQ(cloud_to_depth_image(far, {.depth_scale = 0.01}).at<std::uint16_t>(0, 0), 7000);
}

TEST(RgbdToCloud, BadInputIsOneInvalidArgument) {
  const Image depth = plane_depth(1000);
  EXPECT_EQ(test::invalid_option_of([&] { rgbd_to_cloud(Image{}, nullptr, kCamera); }), "depth");
  EXPECT_EQ(test::invalid_option_of(
                [&] { rgbd_to_cloud(Image::make(40, 30, 1, PixelType::UInt8), nullptr, kCamera); }),
            "depth");
  EXPECT_EQ(test::invalid_option_of([&] {
              rgbd_to_cloud(Image::make(40, 30, 3, PixelType::UInt16), nullptr, kCamera);
            }),
            "depth");
  PinholeIntrinsics wrong_size = kCamera;
  wrong_size.width = 64;
  EXPECT_EQ(test::invalid_option_of([&] { rgbd_to_cloud(depth, nullptr, wrong_size); }),
            "intrinsics");
  PinholeIntrinsics outside = kCamera;
  outside.cy = 31;
  EXPECT_EQ(test::invalid_option_of([&] { rgbd_to_cloud(depth, nullptr, outside); }), "intrinsics");
  PinholeIntrinsics distorted = kCamera;
  distorted.k1 = 0.1;
  EXPECT_EQ(test::invalid_option_of([&] { rgbd_to_cloud(depth, nullptr, distorted); }),
            "intrinsics");
  EXPECT_EQ(
      test::invalid_option_of([&] { rgbd_to_cloud(depth, nullptr, kCamera, {.depth_scale = 0}); }),
      "depth_scale");
  EXPECT_EQ(
      test::invalid_option_of([&] { rgbd_to_cloud(depth, nullptr, kCamera, {.max_depth = -1}); }),
      "max_depth");
  const Image big_colour = coordinate_colour(80, 60);
  EXPECT_EQ(test::invalid_option_of([&] { rgbd_to_cloud(depth, &big_colour, kCamera); }), "colour");
  EXPECT_EQ(test::invalid_option_of([&] {
              rgbd_to_cloud(depth, &big_colour, kCamera,
                            {.depth_to_colour = Eigen::Matrix4d::Identity()});
            }),
            "depth_to_colour");
  Eigen::Matrix4d scaled = 2 * Eigen::Matrix4d::Identity();
  scaled(3, 3) = 1;
  const PinholeIntrinsics colour_k{
      .width = 80, .height = 60, .fx = 100, .fy = 100, .cx = 40, .cy = 30};
  EXPECT_EQ(test::invalid_option_of([&] {
              rgbd_to_cloud(depth, &big_colour, kCamera,
                            {.colour_intrinsics = colour_k, .depth_to_colour = scaled});
            }),
            "depth_to_colour");
  EXPECT_EQ(test::invalid_option_of([&] {
              rgbd_to_cloud(depth, &big_colour, kCamera, {.colour_intrinsics = kCamera});
            }),
            "colour_intrinsics");
  PointCloud flat = rgbd_to_cloud(depth, nullptr, kCamera);
  flat.set_unorganized();
  EXPECT_EQ(test::invalid_option_of([&] { cloud_to_depth_image(flat); }), "cloud");
  EXPECT_EQ(test::invalid_option_of([&] {
              cloud_to_depth_image(rgbd_to_cloud(depth, nullptr, kCamera),
                                   {.type = PixelType::UInt8});
            }),
            "type");
}

TEST(RgbdToCloud, ADepthWhosePointOverflowsIsInvalid) {
  Image depth = Image::make(40, 30, 1, PixelType::Float32);
  for (std::uint32_t v = 0; v < 30; ++v) {
    for (std::uint32_t u = 0; u < 40; ++u) depth.at<float>(u, v) = 3e38f;
  }
  const PointCloud c = rgbd_to_cloud(depth, nullptr, kCamera);
  std::size_t finite = 0;
  for (const Eigen::Vector3f& p : c.points) {
    EXPECT_TRUE(p.allFinite() || p.array().isNaN().all());  // never infinite
    finite += p.allFinite();
  }
  EXPECT_LT(finite, c.size());  // off the centre column and row, x or y overflow
}
