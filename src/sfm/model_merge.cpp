// Sub-model merging by a RANSAC similarity on shared points, then track union.
#include "cloudforge/sfm/model_merge.hpp"

#include <algorithm>
#include <map>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/similarity_ransac.hpp"

namespace cloudforge {
namespace {

// The merged model's point observed by any of `track`'s keypoints, per point of `model`.
std::vector<std::uint32_t> shared_points(const SfmReconstruction& merged,
                                         const SfmReconstruction& model) {
  std::vector<std::uint32_t> out(model.points.size(), kInvalidId);
  for (std::size_t p = 0; p < model.points.size(); ++p) {
    for (const SfmObservation& o : model.points[p].track) {
      const SfmImage& image = merged.images[o.image];
      if (image.registered && o.keypoint < image.point3d.size() &&
          image.point3d[o.keypoint] != kInvalidId) {
        out[p] = image.point3d[o.keypoint];
        break;
      }
    }
  }
  return out;
}

SfmPose transformed(const SfmPose& pose, const SimilarityTransform& t) {
  // x_cam = R X + t_cam; with X = T^-1(X'), the new rotation is R R_T^T and the centre T(c).
  SfmPose out;
  const Eigen::Matrix3d r = pose.rotation.toRotationMatrix() * t.rotation.transpose();
  out.rotation = Eigen::Quaterniond(r).normalized();
  out.translation = -(r * t.apply(pose.centre()));
  return out;
}

void ensure_keypoint_slots(SfmImage& image) {
  if (image.point3d.size() != image.points.size())
    image.point3d.assign(image.points.size(), kInvalidId);
}

// Brings `model` (already known to share points) into `merged` through `t`.
void absorb(SfmReconstruction& merged, const SfmReconstruction& model, const SimilarityTransform& t,
            const std::vector<std::uint32_t>& shared, const std::vector<bool>& inlier) {
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const SfmImage& src = model.images[i];
    SfmImage& dst = merged.images[i];
    if (!src.registered || dst.registered) continue;
    dst.registered = true;
    dst.pose = transformed(src.pose, t);
    if (dst.points.empty()) dst.points = src.points;  // models may carry only their own keypoints
    ensure_keypoint_slots(dst);
  }
  for (std::size_t p = 0; p < model.points.size(); ++p) {
    const SfmPoint& src = model.points[p];
    const bool join = shared[p] != kInvalidId && inlier[p];
    const std::uint32_t target =
        join ? shared[p] : static_cast<std::uint32_t>(merged.points.size());
    std::vector<SfmObservation> added;
    for (const SfmObservation& o : src.track) {
      SfmImage& image = merged.images[o.image];
      ensure_keypoint_slots(image);
      if (o.keypoint < image.point3d.size() && image.point3d[o.keypoint] == kInvalidId) {
        added.push_back(o);
      }
    }
    if (!join && added.size() < 2) continue;  // a new point needs two views of its own
    for (const SfmObservation& o : added) merged.images[o.image].point3d[o.keypoint] = target;
    if (join) {
      auto& track = merged.points[target].track;
      track.insert(track.end(), added.begin(), added.end());
      std::sort(track.begin(), track.end(), [](const auto& a, const auto& b) {
        return a.image != b.image ? a.image < b.image : a.keypoint < b.keypoint;
      });
    } else {
      SfmPoint point = src;
      point.position = t.apply(src.position);
      point.track = std::move(added);
      merged.points.push_back(std::move(point));
    }
  }
}

}  // namespace

double median_viewing_distance(const SfmReconstruction& model) {
  std::vector<double> d;
  for (const SfmPoint& p : model.points) {
    if (p.track.empty()) continue;
    d.push_back((p.position - model.images[p.track[0].image].pose.centre()).norm());
  }
  if (d.empty()) return 1;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

ModelMergeResult merge_models(const std::vector<SfmReconstruction>& models,
                              const ModelMergeOptions& options) {
  if (models.empty()) throw InvalidArgument("models", "no model to merge");
  for (const auto& m : models) {
    if (m.images.size() != models[0].images.size() ||
        m.cameras.size() != models[0].cameras.size()) {
      throw InvalidArgument("models", "the models hold different images or cameras");
    }
  }
  ModelMergeResult r;
  r.model = models[0];
  for (auto& image : r.model.images) {
    if (image.registered) ensure_keypoint_slots(image);
  }
  const std::size_t n = models.size();
  r.merged.assign(n, false);
  r.transforms.assign(n, SimilarityTransform{});
  r.inliers.assign(n, 0);
  r.merged[0] = true;
  std::vector<bool> tried(n, false);
  tried[0] = true;
  for (;;) {
    // The untried model sharing the most points with what is merged.
    std::size_t best = n, best_count = 0;
    std::vector<std::uint32_t> best_shared;
    for (std::size_t m = 0; m < n; ++m) {
      if (tried[m]) continue;
      std::vector<std::uint32_t> shared = shared_points(r.model, models[m]);
      const auto count = static_cast<std::size_t>(
          std::count_if(shared.begin(), shared.end(), [](auto s) { return s != kInvalidId; }));
      if (best == n || count > best_count) {
        best = m;
        best_count = count;
        best_shared = std::move(shared);
      }
    }
    if (best == n) break;
    tried[best] = true;
    if (best_count < options.min_inliers) {
      r.notes.push_back("model " + std::to_string(best) + " shares " + std::to_string(best_count) +
                        " points with the merged model (" + std::to_string(options.min_inliers) +
                        " needed): left out");
      continue;
    }
    std::vector<Eigen::Vector3f> source, target;
    std::vector<std::size_t> index;
    // Centred on the merged model's first shared point, so that float keeps the precision.
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < best_shared.size(); ++p) {
      if (best_shared[p] == kInvalidId) continue;
      if (index.empty()) origin = r.model.points[best_shared[p]].position;
      source.push_back(models[best].points[p].position.cast<float>());
      target.push_back((r.model.points[best_shared[p]].position - origin).cast<float>());
      index.push_back(p);
    }
    SimilarityRansacOptions ransac;
    ransac.inlier_threshold = options.inlier_fraction * median_viewing_distance(r.model);
    ransac.seed = options.seed + best;
    const SimilarityRansacResult fit = estimate_similarity_ransac(source, target, ransac);
    if (!fit.valid || fit.inlier_count < options.min_inliers) {
      r.notes.push_back("model " + std::to_string(best) + ": no similarity agrees with " +
                        std::to_string(options.min_inliers) + " of its " +
                        std::to_string(best_count) + " shared points: left out");
      continue;
    }
    SimilarityTransform t = fit.transform;
    t.translation += origin;
    std::vector<bool> inlier(models[best].points.size(), false);
    for (std::size_t k = 0; k < index.size(); ++k) inlier[index[k]] = fit.inliers[k];
    absorb(r.model, models[best], t, best_shared, inlier);
    r.merged[best] = true;
    r.transforms[best] = t;
    r.inliers[best] = fit.inlier_count;
  }
  return r;
}

}  // namespace cloudforge
