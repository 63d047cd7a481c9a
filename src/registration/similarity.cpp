#include "cloudforge/registration/similarity.hpp"

#include <cmath>
#include <string>

#include <Eigen/SVD>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

// Relative size below which a singular value of the source spread counts as zero: points on a
// line to within float rounding.
constexpr double kCollinear = 1e-10;

double weight_of(std::span<const double> weights, std::size_t i) {
  return weights.empty() ? 1.0 : weights[i];
}

void check_inputs(std::span<const Eigen::Vector3f> source, std::span<const Eigen::Vector3f> target,
                  std::span<const double> weights) {
  if (source.size() != target.size()) {
    throw InvalidArgument("target", "has " + std::to_string(target.size()) + " points for " +
                                        std::to_string(source.size()) + " source points");
  }
  if (!weights.empty() && weights.size() != source.size()) {
    throw InvalidArgument("weights", "has " + std::to_string(weights.size()) + " values for " +
                                         std::to_string(source.size()) + " pairs");
  }
  std::size_t used = 0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weight_of(weights, i);
    if (!(w >= 0) || !std::isfinite(w)) {
      throw InvalidArgument("weights", "must be finite and >= 0 (pair " + std::to_string(i) + ")");
    }
    if (w > 0 && !(source[i].allFinite() && target[i].allFinite())) {
      throw InvalidArgument("source", "pair " + std::to_string(i) + " has a non-finite point");
    }
    used += w > 0 ? 1 : 0;
  }
  if (used < 3) {
    throw InvalidArgument("source", "needs at least 3 weighted pairs, got " + std::to_string(used));
  }
}

}  // namespace

SimilarityEstimate estimate_similarity(std::span<const Eigen::Vector3f> source,
                                       std::span<const Eigen::Vector3f> target,
                                       std::span<const double> weights,
                                       const SimilarityOptions& options) {
  check_inputs(source, target, weights);
  double total = 0;
  Eigen::Vector3d mean_s = Eigen::Vector3d::Zero(), mean_t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weight_of(weights, i);
    if (w == 0) continue;  // a pair left out may hold NaN: 0 * NaN is NaN
    total += w;
    mean_s += w * source[i].cast<double>();
    mean_t += w * target[i].cast<double>();
  }
  mean_s /= total;
  mean_t /= total;
  // Cross-covariance of the centred pairs, and the source's own scatter: its trace is the spread
  // the scale divides by, and its rank says whether the rotation is determined (collinear
  // sources leave the rotation about their line free whatever the targets are).
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero(), scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weight_of(weights, i);
    if (w == 0) continue;
    const Eigen::Vector3d s = source[i].cast<double>() - mean_s;
    const Eigen::Vector3d t = target[i].cast<double>() - mean_t;
    cov += w * t * s.transpose();
    scatter += w * s * s.transpose();
  }
  cov /= total;
  const double spread = scatter.trace() / total;
  const Eigen::Vector3d extent = Eigen::JacobiSVD<Eigen::Matrix3d>(scatter).singularValues();
  if (!(extent(1) > kCollinear * extent(0))) {
    throw InvalidArgument("source",
                          "the weighted points are collinear or coincident: the "
                          "rotation about their line is undetermined");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sign(1, 1, 1);
  // A reflection fits mirrored data better, but is not a pose: flip the weakest axis instead.
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) sign(2) = -1;
  SimilarityEstimate out;
  out.transform.rotation = svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
  out.transform.scale = options.with_scale ? svd.singularValues().dot(sign) / spread : 1.0;
  out.transform.translation = mean_t - out.transform.scale * out.transform.rotation * mean_s;
  double sum = 0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weight_of(weights, i);
    if (w == 0) continue;
    sum += w *
           (target[i].cast<double>() - out.transform.apply(source[i].cast<double>())).squaredNorm();
  }
  out.rms = std::sqrt(sum / total);
  out.weight = total;
  return out;
}

}  // namespace cloudforge
