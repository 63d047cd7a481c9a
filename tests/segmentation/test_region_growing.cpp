// Region growing by normals on a box (six faces, PCA normals), PCL's size limits, and the
// missing-input errors that name the stage computing normals.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/segmentation/region_growing.hpp"

namespace cloudforge {
namespace {

constexpr int kSide = 30;  // samples per face edge

// The surface of the cube [0, 1]^3 sampled at cell centres, face by face (face f holds points
// f * kSide^2 .. (f + 1) * kSide^2 - 1), with PCA normals and curvature.
PointCloud box() {
  PointCloud cloud;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float side : {0.f, 1.f}) {
      for (int i = 0; i < kSide; ++i) {
        for (int j = 0; j < kSide; ++j) {
          Eigen::Vector3f p;
          p[axis] = side;
          p[(axis + 1) % 3] = (static_cast<float>(i) + 0.5f) / kSide;
          p[(axis + 2) % 3] = (static_cast<float>(j) + 0.5f) / kSide;
          cloud.points.push_back(p);
        }
      }
    }
  }
  cloud.set_unorganized();
  add_normals(cloud, {.neighborhood = Neighborhood::knn(12)});
  return cloud;
}

TEST(RegionGrowing, FindsTheSixFacesOfABox) {
  const PointCloud cloud = box();
  const Clusters c = estimate_region_growing(cloud, {.k = 12, .smoothness_deg = 10});
  std::set<int> face_labels;
  for (int f = 0; f < 6; ++f) {
    std::map<int, int> votes;
    for (int i = 0; i < kSide * kSide; ++i) ++votes[c.labels[f * kSide * kSide + i]];
    const auto best = std::max_element(votes.begin(), votes.end(),
                                       [](auto& a, auto& b) { return a.second < b.second; });
    EXPECT_NE(best->first, -1);
    // Every point off the face's border rows; the border's blended normals may go elsewhere.
    EXPECT_GE(best->second, (kSide - 2) * (kSide - 2)) << "face " << f;
    face_labels.insert(best->first);
  }
  EXPECT_EQ(face_labels.size(), 6u);  // six different regions
  // The faces are the largest regions; edge points form (at most) small leftovers.
  const Clusters big = estimate_region_growing(
      cloud, {.k = 12, .smoothness_deg = 10, .min_cluster_size = kSide * kSide / 2});
  EXPECT_EQ(big.size(), 6u);
  EXPECT_EQ(big.dropped, c.size() - 6);
}

TEST(RegionGrowing, ALooseAngleJoinsTheFacesAndSizeLimitsDrop) {
  const PointCloud cloud = box();
  const Clusters one =
      estimate_region_growing(cloud, {.k = 12, .smoothness_deg = 90, .curvature_threshold = 1.0});
  EXPECT_EQ(one.size(), 1u);
  EXPECT_EQ(one.indices[0].size(), cloud.size());
  const Clusters none = estimate_region_growing(
      cloud, {.k = 12, .smoothness_deg = 90, .curvature_threshold = 1.0, .max_cluster_size = 100});
  EXPECT_EQ(none.size(), 0u);
  EXPECT_EQ(none.dropped, 1u);
  EXPECT_EQ(none.labels[0], -1);
}

TEST(RegionGrowing, SameLabelsForOneThreadAndAll) {
  const PointCloud cloud = box();
  set_thread_limit(1);
  const Clusters one = estimate_region_growing(cloud, {.k = 12, .smoothness_deg = 10});
  set_thread_limit(0);
  EXPECT_EQ(one.labels, estimate_region_growing(cloud, {.k = 12, .smoothness_deg = 10}).labels);
}

TEST(RegionGrowing, MissingNormalsOrCurvatureNameTheNormalsStage) {
  PointCloud cloud = box();
  PointCloud no_normals = cloud;
  no_normals.normals.clear();
  try {
    estimate_region_growing(no_normals);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "normals");
    EXPECT_NE(std::string(e.what()).find("features.normals"), std::string::npos);
  }
  PointCloud no_curvature = cloud;
  no_curvature.extra.remove("curvature");
  try {
    estimate_region_growing(no_curvature);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "curvature");
    EXPECT_NE(std::string(e.what()).find("features.normals"), std::string::npos);
  }
  const auto option_of = [&](const RegionGrowingOptions& o) {
    try {
      estimate_region_growing(cloud, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  EXPECT_EQ(option_of({.k = 1}), "k");
  EXPECT_EQ(option_of({.smoothness_deg = 0}), "smoothness_deg");
  EXPECT_EQ(option_of({.smoothness_deg = std::nan("")}), "smoothness_deg");
  EXPECT_EQ(option_of({.curvature_threshold = -1}), "curvature_threshold");
  EXPECT_EQ(option_of({.min_cluster_size = 5, .max_cluster_size = 4}), "max_cluster_size");
  EXPECT_THROW(estimate_region_growing(PointCloud{}), InvalidArgument);
}

TEST(RegionGrowing, PointsWithNanNormalsStayUnlabelled) {
  PointCloud cloud = box();
  cloud.normals[100] = Eigen::Vector3f::Constant(std::nanf(""));
  const Clusters c = estimate_region_growing(cloud, {.k = 12, .smoothness_deg = 10});
  EXPECT_EQ(c.labels[100], -1);
  EXPECT_GE(c.labels[101], 0);
}

}  // namespace
}  // namespace cloudforge
