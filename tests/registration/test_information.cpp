// The information matrix against its meaning (delta^T I delta is the summed squared motion of the
// paired points under a small motion delta on the left, in the target's frame), and the degenerate
// directions of a plane (slides and spins), a sphere (spins) and a box corner (none).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/information.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

// Exp(delta) to first order: rotation vector (rx, ry, rz), then translation.
Eigen::Isometry3d small_motion(const Vector6d& d) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 0) m.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
  m.translation() = d.tail<3>();
  return m;
}

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  t.translation() = Eigen::Vector3d(0.3, -0.2, 0.7);
  return t;
}

PointCloud moved(const PointCloud& c, const Eigen::Isometry3d& t) {
  PointCloud out = c;
  for (auto& p : out.points) p = (t * p.cast<double>()).cast<float>();
  for (auto& n : out.normals) n = (t.linear() * n.cast<double>()).cast<float>();
  return out;
}

// z = 0, x and y in [-1, 1], normals +z.
PointCloud plane() {
  return test::plane_grid({-1, -1, 0}, {1, 0, 0}, {0, 1, 0}, 41, 41, 0.05f, 0.05f,
                          Eigen::Vector3f(0, 0, 1));
}

// Three faces of the unit cube meeting at the origin, with their normals.
PointCloud box_corner() {
  const PointCloud a = test::plane_grid({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 21, 21, 0.05f, 0.05f,
                                        Eigen::Vector3f(0, 0, 1));
  const PointCloud b = test::plane_grid({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 21, 21, 0.05f, 0.05f,
                                        Eigen::Vector3f(1, 0, 0));
  const PointCloud c = test::plane_grid({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 21, 21, 0.05f, 0.05f,
                                        Eigen::Vector3f(0, 1, 0));
  const PointCloud* all[] = {&a, &b, &c};
  return concatenate(all);
}

TEST(Information, WeighsTheSquaredMotionOfThePairsInTheTargetFrame) {
  const PointCloud target = test::bumpy_sphere(2000, 3);
  const Eigen::Isometry3d t = some_pose();
  const PointCloud source = moved(target, t.inverse());  // t maps it back onto the target
  const Matrix6d info = estimate_information_matrix(source, target, t, 0.01);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1e-5);
  for (int trial = 0; trial < 5; ++trial) {
    Vector6d d;
    for (int k = 0; k < 6; ++k) d(k) = g(rng);
    double sum = 0;
    for (const auto& p : source.points) {
      const Eigen::Vector3d x = t * p.cast<double>();
      sum += (small_motion(d) * x - x).squaredNorm();
    }
    EXPECT_NEAR(d.dot(info * d), sum, 1e-3 * sum);
  }
  // Point-to-point: the translation block counts the pairs.
  EXPECT_NEAR((info.bottomRightCorner<3, 3>() - 2000 * Eigen::Matrix3d::Identity()).norm(), 0,
              1e-9);
}

TEST(Information, PointToPlaneWeighsTheMotionAlongTheNormals) {
  // Off the origin, so rotations and translations mix.
  const PointCloud target = moved(test::sphere_with_normals(1500, 0.8f, 9),
                                  Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.3)));
  const Matrix6d info = estimate_information_matrix(target, target, Eigen::Isometry3d::Identity(),
                                                    0.01, InformationResidual::PointToPlane);
  Vector6d d;
  d << 2e-5, -1e-5, 3e-5, 1e-5, 2e-5, -2e-5;
  double sum = 0;
  for (std::size_t i = 0; i < target.size(); ++i) {
    const Eigen::Vector3d x = target.points[i].cast<double>();
    const double along = target.normals[i].cast<double>().dot(small_motion(d) * x - x);
    sum += along * along;
  }
  EXPECT_NEAR(d.dot(info * d), sum, 1e-3 * sum);
}

TEST(Information, FromKnownPairsItIsWhatTheSearchAddsUp) {
  // A cloud on itself: every point pairs with itself, so both sum the same target points.
  const PointCloud c = test::bumpy_sphere(2000, 3);
  const Matrix6d searched = estimate_information_matrix(c, c, Eigen::Isometry3d::Identity(), 1e-6);
  const Matrix6d given = point_to_point_information(c.points);
  EXPECT_LT((searched - given).cwiseAbs().maxCoeff(), 1e-9 * searched.cwiseAbs().maxCoeff());
  EXPECT_DOUBLE_EQ(given(3, 3), 2000.0);  // the translation block counts the pairs
}

TEST(Information, OnlyPairsWithinTheDistanceCount) {
  const PointCloud target = plane();
  const PointCloud far = moved(target, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2)));
  EXPECT_EQ(estimate_information_matrix(far, target, Eigen::Isometry3d::Identity(), 0.1),
            Matrix6d::Zero());
  const Matrix6d near =
      estimate_information_matrix(far, target, Eigen::Isometry3d::Identity(), 0.3);
  EXPECT_EQ(near(5, 5), 41.0 * 41.0);
}

TEST(Information, APlaneSlidesAndSpinsAboutItsNormal) {
  const PointCloud p = plane();
  const Matrix6d info = estimate_information_matrix(p, p, Eigen::Isometry3d::Identity(), 0.01,
                                                    InformationResidual::PointToPlane);
  const DegenerateDirections d = degenerate_directions(info);
  ASSERT_EQ(d.directions.size(), 3u);
  for (const Vector6d& v : d.directions) {
    // Inside span{rz, tx, ty}: no tilt, no motion along the normal.
    EXPECT_NEAR(std::hypot(v(0), v(1), v(5)), 0, 1e-9) << v.transpose();
  }
  // Point-to-point counts the sliding as constrained: the pose-graph weight, not a test of it.
  EXPECT_FALSE(
      degenerate_directions(estimate_information_matrix(p, p, Eigen::Isometry3d::Identity(), 0.01))
          .degenerate());
}

TEST(Information, ASphereSpinsFreely) {
  const PointCloud s = test::sphere_with_normals(3000, 1.0f, 4);
  const DegenerateDirections d = degenerate_directions(estimate_information_matrix(
      s, s, Eigen::Isometry3d::Identity(), 0.01, InformationResidual::PointToPlane));
  ASSERT_EQ(d.directions.size(), 3u);
  for (const Vector6d& v : d.directions) EXPECT_NEAR(v.tail<3>().norm(), 0, 1e-6);
  EXPECT_GT(d.eigenvalues(3), 100);  // translations: about n / 3 each
}

TEST(Information, ABoxCornerIsFullyConstrained) {
  const PointCloud c = box_corner();
  const DegenerateDirections d = degenerate_directions(estimate_information_matrix(
      c, c, Eigen::Isometry3d::Identity(), 0.01, InformationResidual::PointToPlane));
  EXPECT_FALSE(d.degenerate()) << d.eigenvalues.transpose();
  EXPECT_GT(d.eigenvalues(0), 1e-2 * d.eigenvalues(5));
}

TEST(Information, BadInputIsRefused) {
  const PointCloud p = plane();
  PointCloud bare = p;
  bare.normals.clear();
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.01;
  EXPECT_THROW(estimate_information_matrix(p, p, scaled, 0.1), InvalidArgument);
  EXPECT_THROW(estimate_information_matrix(p, p, Eigen::Isometry3d::Identity(), 0),
               InvalidArgument);
  EXPECT_THROW(estimate_information_matrix(p, bare, Eigen::Isometry3d::Identity(), 0.1,
                                           InformationResidual::PointToPlane),
               InvalidArgument);
  Matrix6d bad = Matrix6d::Identity();
  bad(2, 3) = NAN;
  EXPECT_THROW(degenerate_directions(bad), InvalidArgument);
  EXPECT_THROW(degenerate_directions(Matrix6d::Identity(), 1.0), InvalidArgument);
  EXPECT_EQ(degenerate_directions(Matrix6d::Zero()).directions.size(), 6u);
}

TEST(Information, SameBitsWhateverTheThreadCount) {
  const PointCloud target = test::bumpy_sphere(20000, 8);
  const PointCloud source = moved(target, some_pose().inverse());
  set_thread_limit(1);
  const Matrix6d one = estimate_information_matrix(source, target, some_pose(), 0.02);
  set_thread_limit(4);
  const Matrix6d four = estimate_information_matrix(source, target, some_pose(), 0.02);
  set_thread_limit(0);
  EXPECT_EQ(one, four);
}

}  // namespace
}  // namespace cloudforge
