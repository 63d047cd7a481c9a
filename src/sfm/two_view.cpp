#include "cloudforge/sfm/two_view.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/triangulation.hpp"
#include "sfm/usac_params.hpp"

namespace cloudforge {
namespace {

cv::Matx33d pinhole_k(const SfmCamera& camera) {
  const Eigen::Vector2d f = camera_focal(camera), c = camera_principal_point(camera);
  return {f.x(), 0, c.x(), 0, f.y(), c.y(), 0, 0, 1};
}

// Runs one OpenCV estimator; an empty matrix or an OpenCV exception is no model.
template <typename Estimate>
std::size_t run_model(Estimate estimate, std::size_t n, Eigen::Matrix3d& model,
                      std::vector<unsigned char>& mask) {
  mask.assign(n, 0);
  cv::Mat m;
  cv::Mat cv_mask;
  try {
    m = estimate(cv_mask);
  } catch (const cv::Exception&) {
    return 0;
  }
  if (m.rows < 3 || m.cols != 3 || cv_mask.total() != n) return 0;
  cv::Mat top = m.rowRange(0, 3);
  top.convertTo(top, CV_64F);
  cv::cv2eigen(top, model);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mask[i] = cv_mask.at<unsigned char>(static_cast<int>(i)) != 0;
    count += mask[i];
  }
  return model.allFinite() ? count : 0;
}

// Inliers of a fundamental matrix: squared Sampson distance at most threshold^2.
std::size_t count_epipolar_inliers(const Eigen::Matrix3d& f, const std::vector<cv::Point2d>& a,
                                   const std::vector<cv::Point2d>& b, double threshold,
                                   std::vector<unsigned char>& mask) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d xa(a[i].x, a[i].y, 1), xb(b[i].x, b[i].y, 1);
    const Eigen::Vector3d fa = f * xa, fb = f.transpose() * xb;
    const double num = xb.dot(fa);
    const double den = fa.head<2>().squaredNorm() + fb.head<2>().squaredNorm();
    mask[i] = den > 0 && num * num <= threshold * threshold * den;
    count += mask[i];
  }
  return count;
}

// Inliers of a homography: |b - H a| at most threshold.
std::size_t count_homography_inliers(const Eigen::Matrix3d& h, const std::vector<cv::Point2d>& a,
                                     const std::vector<cv::Point2d>& b, double threshold,
                                     std::vector<unsigned char>& mask) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d p = h * Eigen::Vector3d(a[i].x, a[i].y, 1);
    const Eigen::Vector2d d = p.head<2>() / p.z() - Eigen::Vector2d(b[i].x, b[i].y);
    mask[i] = p.z() != 0 && d.squaredNorm() <= threshold * threshold;
    count += mask[i];
  }
  return count;
}

// Essential matrix closest to m (two equal singular values, one zero).
Eigen::Matrix3d project_to_essential(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double s = 0.5 * (svd.singularValues()[0] + svd.singularValues()[1]);
  return svd.matrixU() * Eigen::Vector3d(s, s, 0).asDiagonal() * svd.matrixV().transpose();
}

struct PoseCandidate {
  SfmPose pose;
  std::size_t in_front = 0;
  double median_angle = 0;
};

// Triangulates the masked correspondences (normalized coordinates) with a at the origin and b at
// `pose`: how many lie in front of both cameras and their median triangulation angle.
PoseCandidate score_pose(const Eigen::Matrix3d& rot, const Eigen::Vector3d& t,
                         const std::vector<cv::Point2d>& na, const std::vector<cv::Point2d>& nb,
                         const std::vector<unsigned char>& mask) {
  PoseCandidate c;
  if (!rot.allFinite() || !t.allFinite() || !(t.norm() > 0)) return c;
  c.pose.rotation = Eigen::Quaterniond(rot).normalized();
  c.pose.translation = t.normalized();
  const SfmPose a;
  const std::array<SfmPose, 2> poses{a, c.pose};
  std::vector<double> angles;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const std::array<Eigen::Vector2d, 2> obs{Eigen::Vector2d(na[i].x, na[i].y),
                                             Eigen::Vector2d(nb[i].x, nb[i].y)};
    const auto x = triangulate_dlt(poses, obs);
    if (!x || !(x->z() > 0) || !(c.pose.to_camera(*x).z() > 0)) continue;
    angles.push_back(triangulation_angle(a.centre(), c.pose.centre(), *x));
  }
  c.in_front = angles.size();
  if (!angles.empty()) {
    const auto mid = angles.begin() + static_cast<std::ptrdiff_t>(angles.size() / 2);
    std::nth_element(angles.begin(), mid, angles.end());
    c.median_angle = *mid;
  }
  return c;
}

// The four (R, t) of an essential matrix, scored; the best (most points in front) is returned.
PoseCandidate pose_from_essential(const Eigen::Matrix3d& e, const std::vector<cv::Point2d>& na,
                                  const std::vector<cv::Point2d>& nb,
                                  const std::vector<unsigned char>& mask) {
  cv::Mat cv_e, r1, r2, t;
  cv::eigen2cv(e, cv_e);
  PoseCandidate best;
  try {
    cv::decomposeEssentialMat(cv_e, r1, r2, t);
  } catch (const cv::Exception&) {
    return best;
  }
  Eigen::Matrix3d ra, rb;
  Eigen::Vector3d tr;
  cv::cv2eigen(r1, ra);
  cv::cv2eigen(r2, rb);
  cv::cv2eigen(t, tr);
  for (const Eigen::Matrix3d* r : {&ra, &rb}) {
    for (const double sign : {1.0, -1.0}) {
      const PoseCandidate c = score_pose(*r, sign * tr, na, nb, mask);
      if (c.in_front > best.in_front) best = c;
    }
  }
  return best;
}

// The homography's decompositions (normalized coordinates), scored like the essential's.
PoseCandidate pose_from_homography(const Eigen::Matrix3d& h, const std::vector<cv::Point2d>& na,
                                   const std::vector<cv::Point2d>& nb,
                                   const std::vector<unsigned char>& mask) {
  cv::Mat cv_h;
  cv::eigen2cv(h, cv_h);
  std::vector<cv::Mat> rs, ts, normals;
  PoseCandidate best;
  try {
    cv::decomposeHomographyMat(cv_h, cv::Mat::eye(3, 3, CV_64F), rs, ts, normals);
  } catch (const cv::Exception&) {
    return best;
  }
  for (std::size_t k = 0; k < rs.size(); ++k) {
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    cv::cv2eigen(rs[k], r);
    cv::cv2eigen(ts[k], t);
    const PoseCandidate c = score_pose(r, t, na, nb, mask);
    if (c.in_front > best.in_front) best = c;
  }
  return best;
}

}  // namespace

double scaled_max_error(double max_error, std::uint32_t width, std::uint32_t height) {
  const double side = std::max(width, height);
  return max_error * (side > 0 ? side / 3072.0 : 1.0);
}

TwoViewGeometry verify_two_view(const SfmCamera& a, std::span<const Eigen::Vector2d> points_a,
                                const SfmCamera& b, std::span<const Eigen::Vector2d> points_b,
                                std::span<const KeypointMatch> matches,
                                const TwoViewOptions& options) {
  validate_camera(a);
  validate_camera(b);
  if (!(options.max_error > 0)) throw InvalidArgument("max_error", "must be > 0 pixels");
  if (!(options.confidence > 0 && options.confidence < 1)) {
    throw InvalidArgument("confidence", "must be in (0, 1)");
  }
  if (options.max_iterations == 0) throw InvalidArgument("max_iterations", "must be >= 1");
  for (const auto& m : matches) {
    if (m.a >= points_a.size() || m.b >= points_b.size()) {
      throw InvalidArgument(
          "matches", "keypoint index " + std::to_string(std::max(m.a, m.b)) + " out of range");
    }
  }
  TwoViewGeometry g;
  const std::size_t n = matches.size();
  if (n < std::max<std::size_t>(options.min_num_inliers, 8)) return g;

  // Undistorted points: normalized, and back in pinhole pixels (K without distortion).
  const cv::Matx33d ka = pinhole_k(a), kb = pinhole_k(b);
  std::vector<cv::Point2d> na(n), nb(n), ua(n), ub(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d qa = camera_pixel_to_normalized(a, points_a[matches[i].a]);
    const Eigen::Vector2d qb = camera_pixel_to_normalized(b, points_b[matches[i].b]);
    na[i] = {qa.x(), qa.y()};
    nb[i] = {qb.x(), qb.y()};
    ua[i] = {ka(0, 0) * qa.x() + ka(0, 2), ka(1, 1) * qa.y() + ka(1, 2)};
    ub[i] = {kb(0, 0) * qb.x() + kb(0, 2), kb(1, 1) * qb.y() + kb(1, 2)};
  }
  const double threshold = 0.5 * (scaled_max_error(options.max_error, a.width, a.height) +
                                  scaled_max_error(options.max_error, b.width, b.height));
  SplitMix64 rng(options.seed ^ 0x5f3759df2a1b3c4dull);
  const auto params = [&] {
    return sfm_detail::usac_params(threshold, options.confidence, options.max_iterations, rng);
  };
  std::vector<unsigned char> mask_e, mask_f, mask_h;
  const cv::UsacParams pe = params(), pf = params(), ph = params();
  g.num_inliers_e = run_model(
      [&](cv::Mat& mask) {
        return cv::findEssentialMat(ua, ub, cv::Mat(ka), cv::Mat(kb), cv::Mat(), cv::Mat(), mask,
                                    pe);
      },
      n, g.essential, mask_e);
  g.num_inliers_f =
      run_model([&](cv::Mat& mask) { return cv::findFundamentalMat(ua, ub, mask, pf); }, n,
                g.fundamental, mask_f);
  g.num_inliers_h = run_model([&](cv::Mat& mask) { return cv::findHomography(ua, ub, mask, ph); },
                              n, g.homography, mask_h);
  // The three models' inliers recounted with one metric and threshold (Sampson distance for E
  // and F, transfer error for H, in undistorted pixels), so their counts compare like COLMAP's.
  {
    Eigen::Matrix3d eka, ekb;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        eka(r, c) = ka(r, c);
        ekb(r, c) = kb(r, c);
      }
    }
    if (g.num_inliers_e > 0) {
      const Eigen::Matrix3d fe = ekb.inverse().transpose() * g.essential * eka.inverse();
      g.num_inliers_e = count_epipolar_inliers(fe, ua, ub, threshold, mask_e);
    }
    if (g.num_inliers_f > 0) {
      g.num_inliers_f = count_epipolar_inliers(g.fundamental, ua, ub, threshold, mask_f);
    }
    if (g.num_inliers_h > 0) {
      g.num_inliers_h = count_homography_inliers(g.homography, ua, ub, threshold, mask_h);
    }
  }

  // COLMAP's decision (two_view_geometry.cc, EstimateCalibrated).
  const double ne = static_cast<double>(g.num_inliers_e);
  const double nf = static_cast<double>(g.num_inliers_f);
  const double nh = static_cast<double>(g.num_inliers_h);
  const std::size_t min_inliers = options.min_num_inliers;
  const std::vector<unsigned char>* best = nullptr;
  std::size_t best_count = 0;
  bool homography_dominates = false;
  if (g.num_inliers_e >= min_inliers && ne >= options.min_e_f_inlier_ratio * nf) {
    g.config = TwoViewConfig::Calibrated;
    best = ne >= nf ? &mask_e : &mask_f;
    best_count = std::max(g.num_inliers_e, g.num_inliers_f);
    homography_dominates = nh > options.max_h_inlier_ratio * ne;
  } else if (g.num_inliers_f >= min_inliers) {
    g.config = TwoViewConfig::Uncalibrated;
    best = &mask_f;
    best_count = g.num_inliers_f;
    homography_dominates = nh > options.max_h_inlier_ratio * nf;
  } else if (g.num_inliers_h >= min_inliers) {
    homography_dominates = true;
  } else {
    return g;
  }
  // A dominating homography also gives the inlier set when it has more inliers.
  if (homography_dominates && g.num_inliers_h > best_count) best = &mask_h;
  for (std::size_t i = 0; i < n; ++i) {
    if ((*best)[i]) g.inliers.push_back(matches[i]);
  }

  // Relative pose: from E when it is the calibrated model, else from K_b^T F K_a; from the
  // homography's decomposition when it dominates (E and F are ill-conditioned on a plane).
  Eigen::Matrix3d eka, ekb;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      eka(r, c) = ka(r, c);
      ekb(r, c) = kb(r, c);
    }
  }
  PoseCandidate pose;
  if (homography_dominates) {
    const Eigen::Matrix3d hn = ekb.inverse() * g.homography * eka;
    pose = pose_from_homography(hn / hn(2, 2), na, nb, mask_h);
  } else if (g.config == TwoViewConfig::Calibrated) {
    pose = pose_from_essential(g.essential, na, nb, mask_e);
  } else {
    const Eigen::Matrix3d e = project_to_essential(ekb.transpose() * g.fundamental * eka);
    pose = pose_from_essential(e, na, nb, mask_f);
  }
  if (pose.in_front >= min_inliers) {
    g.relative_pose = pose.pose;
    g.triangulation_angle = pose.median_angle;
    g.has_pose = true;
  }
  if (homography_dominates) {
    const bool parallax = g.has_pose && g.triangulation_angle >= options.min_panoramic_angle;
    g.config = parallax ? TwoViewConfig::Planar : TwoViewConfig::Panoramic;
    if (!parallax) g.has_pose = false;
  }
  return g;
}

}  // namespace cloudforge
