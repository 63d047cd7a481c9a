// Camera errors after the least-squares similarity between the model's and the true centres.
#include "cloudforge/sfm/camera_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/similarity.hpp"

namespace cloudforge {
namespace {

std::string file_name(const std::string& name) {
  return std::filesystem::path(name).filename().string();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double rotation_angle_deg(const Eigen::Matrix3d& r) {
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace

std::vector<TrueCamera> cameras_of(const SfmReconstruction& model) {
  std::vector<TrueCamera> out;
  for (const auto& image : model.images) {
    if (!image.registered) continue;
    TrueCamera c;
    c.name = image.name;
    c.pose = image.pose;
    if (image.camera < model.cameras.size()) {
      c.width = model.cameras[image.camera].width;
      c.height = model.cameras[image.camera].height;
    }
    out.push_back(std::move(c));
  }
  return out;
}

CameraComparison compare_cameras(const SfmReconstruction& model,
                                 std::span<const TrueCamera> truth) {
  std::map<std::string, const SfmImage*> by_name;
  for (const auto& image : model.images) {
    if (image.registered) by_name.emplace(file_name(image.name), &image);
  }
  CameraComparison result;
  std::vector<const SfmImage*> paired(truth.size(), nullptr);
  std::vector<std::size_t> pairs;  // true cameras the model registered
  Eigen::Vector3d mean_source = Eigen::Vector3d::Zero(), mean_target = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto it = by_name.find(file_name(truth[i].name));
    if (it == by_name.end()) continue;
    paired[i] = it->second;
    for (const std::size_t j : pairs) {
      result.scene_extent =
          std::max(result.scene_extent, (truth[i].pose.centre() - truth[j].pose.centre()).norm());
    }
    pairs.push_back(i);
    mean_source += paired[i]->pose.centre();
    mean_target += truth[i].pose.centre();
  }
  if (pairs.size() < 3) {
    throw InvalidArgument("truth",
                          std::to_string(pairs.size()) +
                              " registered images match a true camera by name (3 or more needed)");
  }
  if (!(result.scene_extent > 0) || !std::isfinite(result.scene_extent)) {
    throw InvalidArgument("truth",
                          "the true camera centres coincide (or are not finite): "
                          "no similarity can be fitted to them");
  }
  // Centred in double before the float fit, so that survey coordinates keep their precision.
  mean_source /= static_cast<double>(pairs.size());
  mean_target /= static_cast<double>(pairs.size());
  std::vector<Eigen::Vector3f> source, target;  // model centres -> true centres
  for (const std::size_t i : pairs) {
    source.push_back((paired[i]->pose.centre() - mean_source).cast<float>());
    target.push_back((truth[i].pose.centre() - mean_target).cast<float>());
  }
  const SimilarityEstimate fit = estimate_similarity(source, target);
  SimilarityTransform& a = result.alignment;
  a = fit.transform;
  a.translation = mean_target + a.translation - a.scale * a.rotation * mean_source;

  std::vector<double> centre_errors, rotation_errors;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    CameraError e;
    e.name = truth[i].name;
    if (paired[i]) {
      e.registered = true;
      e.centre_error = (a.apply(paired[i]->pose.centre()) - truth[i].pose.centre()).norm();
      // Model world_to_camera R_m; in the true world it is R_m * A^T.
      const Eigen::Matrix3d aligned =
          paired[i]->pose.rotation.toRotationMatrix() * a.rotation.transpose();
      e.rotation_error_deg =
          rotation_angle_deg(aligned * truth[i].pose.rotation.toRotationMatrix().transpose());
      centre_errors.push_back(e.centre_error);
      rotation_errors.push_back(e.rotation_error_deg);
      ++result.registered;
    }
    result.cameras.push_back(std::move(e));
  }
  result.median_centre_error = median(centre_errors);
  result.max_centre_error = *std::max_element(centre_errors.begin(), centre_errors.end());
  result.median_rotation_error_deg = median(rotation_errors);
  result.max_rotation_error_deg = *std::max_element(rotation_errors.begin(), rotation_errors.end());
  return result;
}

}  // namespace cloudforge
