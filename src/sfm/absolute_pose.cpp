#include "cloudforge/sfm/absolute_pose.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/two_view.hpp"
#include "sfm/usac_params.hpp"

namespace cloudforge {
namespace {

SfmPose pose_from_cv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rot;
  Eigen::Vector3d t;
  cv::cv2eigen(r, rot);
  cv::cv2eigen(tvec, t);
  SfmPose pose;
  pose.rotation = Eigen::Quaterniond(rot).normalized();
  pose.translation = t;
  return pose;
}

}  // namespace

AbsolutePoseResult estimate_absolute_pose(const SfmCamera& camera,
                                          std::span<const Eigen::Vector2d> pixels,
                                          std::span<const Eigen::Vector3d> points,
                                          const AbsolutePoseOptions& options) {
  validate_camera(camera);
  if (pixels.size() != points.size()) {
    throw InvalidArgument("points", "needs one 3D point per pixel");
  }
  if (!(options.max_error > 0)) throw InvalidArgument("max_error", "must be > 0 pixels");
  if (!(options.confidence > 0 && options.confidence < 1)) {
    throw InvalidArgument("confidence", "must be in (0, 1)");
  }
  if (options.max_iterations == 0) throw InvalidArgument("max_iterations", "must be >= 1");
  AbsolutePoseResult out;
  const std::size_t n = pixels.size();
  if (n < std::max<std::size_t>(4, options.min_num_inliers)) return out;

  // Undistorted pixels of a pinhole camera with the same focal lengths and principal point.
  const Eigen::Vector2d f = camera_focal(camera), c = camera_principal_point(camera);
  const cv::Matx33d k(f.x(), 0, c.x(), 0, f.y(), c.y(), 0, 0, 1);
  std::vector<cv::Point2d> image(n);
  std::vector<cv::Point3d> object(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = camera_pixel_to_normalized(camera, pixels[i]);
    image[i] = {f.x() * q.x() + c.x(), f.y() * q.y() + c.y()};
    object[i] = {points[i].x(), points[i].y(), points[i].z()};
  }
  const double threshold = scaled_max_error(options.max_error, camera.width, camera.height);
  SplitMix64 rng(options.seed ^ 0x2545f4914f6cdd1dull);
  const cv::UsacParams params =
      sfm_detail::usac_params(threshold, options.confidence, options.max_iterations, rng);
  cv::Mat rvec, tvec, cv_inliers;
  cv::Mat km(k);
  try {
    if (!cv::solvePnPRansac(object, image, km, cv::Mat(), rvec, tvec, cv_inliers, params)) {
      return out;
    }
  } catch (const cv::Exception&) {
    return out;
  }
  if (rvec.empty() || tvec.empty()) return out;
  rvec.convertTo(rvec, CV_64F);
  tvec.convertTo(tvec, CV_64F);
  // Refinement on the RANSAC inliers (Levenberg-Marquardt), then the final inlier set through
  // the full camera model.
  std::vector<cv::Point2d> in_image;
  std::vector<cv::Point3d> in_object;
  for (int i = 0; i < static_cast<int>(cv_inliers.total()); ++i) {
    const auto idx = static_cast<std::size_t>(cv_inliers.at<int>(i));
    in_image.push_back(image[idx]);
    in_object.push_back(object[idx]);
  }
  if (in_image.size() >= 4) {
    try {
      cv::solvePnPRefineLM(in_object, in_image, km, cv::Mat(), rvec, tvec);
    } catch (const cv::Exception&) {
      // keep the RANSAC pose
    }
  }
  out.pose = pose_from_cv(rvec, tvec);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x = out.pose.to_camera(points[i]);
    if (!(x.z() > 0)) continue;
    const double e2 = (camera_project(camera, x) - pixels[i]).squaredNorm();
    if (e2 <= threshold * threshold) {
      out.inliers.push_back(static_cast<std::uint32_t>(i));
      sum += e2;
    }
  }
  if (!out.inliers.empty())
    out.rms_error = std::sqrt(sum / static_cast<double>(out.inliers.size()));
  out.success =
      out.pose.translation.allFinite() && out.inliers.size() >= options.min_num_inliers &&
      static_cast<double>(out.inliers.size()) >= options.min_inlier_ratio * static_cast<double>(n);
  return out;
}

}  // namespace cloudforge
