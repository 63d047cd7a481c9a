// FPFH RANSAC with pre-rejection: cheap geometric checks on each sample of 3 matches discard
// most of them before the costly score over the whole source.
#include <array>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/registration/similarity.hpp"
#include "registration/global_common.hpp"
#include "registration/ransac_loop.hpp"

namespace cloudforge {
namespace {

namespace rd = registration::detail;

void check_options(const RansacOptions& o) {
  rd::check_distance(o.max_correspondence_distance, "max_correspondence_distance");
  if (!(o.edge_similarity >= 0 && o.edge_similarity < 1)) {
    throw InvalidArgument("edge_similarity", "must be in [0, 1)");
  }
  if (!(o.max_normal_angle_deg >= 0 && o.max_normal_angle_deg < 180)) {
    throw InvalidArgument("max_normal_angle_deg", "must be in [0, 180) degrees");
  }
  if (o.max_iterations == 0) throw InvalidArgument("max_iterations", "must be > 0");
  if (!(o.confidence > 0 && o.confidence < 1)) {
    throw InvalidArgument("confidence", "must be in (0, 1)");
  }
}

// Everything one sample needs to read: the matched points, and their normals when checked.
struct Matches {
  std::vector<Eigen::Vector3f> from, to, from_normal, to_normal;
};

Matches gather(const PointCloud& source, const PointCloud& target,
               const std::vector<FeatureCorrespondence>& pairs, bool normals) {
  Matches m;
  for (const auto& p : pairs) {
    m.from.push_back(source.points[p.source]);
    m.to.push_back(target.points[p.target]);
    if (normals) {
      m.from_normal.push_back(source.normals[p.source]);
      m.to_normal.push_back(target.normals[p.target]);
    }
  }
  return m;
}

// Edge lengths agree within the similarity ratio, and the source triangle is not degenerate
// (a line leaves the rotation about it free).
bool edges_agree(const Matches& m, const std::array<std::size_t, 3>& s, double similarity) {
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3;
    const double ls = (m.from[s[a]] - m.from[s[b]]).cast<double>().norm();
    const double lt = (m.to[s[a]] - m.to[s[b]]).cast<double>().norm();
    const double longer = std::max(ls, lt);
    if (!(longer > 0) || std::min(ls, lt) < similarity * longer) return false;
  }
  const Eigen::Vector3d u = (m.from[s[1]] - m.from[s[0]]).cast<double>();
  const Eigen::Vector3d v = (m.from[s[2]] - m.from[s[0]]).cast<double>();
  return u.cross(v).norm() > 1e-6 * u.norm() * v.norm();
}

bool normals_agree(const Matches& m, const std::array<std::size_t, 3>& s,
                   const Eigen::Matrix3d& rotation, double min_cos) {
  for (std::size_t k : s) {
    const Eigen::Vector3d ns = rotation * m.from_normal[k].cast<double>();
    const double c = ns.dot(m.to_normal[k].cast<double>());
    if (!(c >= min_cos)) return false;  // NaN normals fail too
  }
  return true;
}

}  // namespace

GlobalResult estimate_ransac_prerejective(const PointCloud& source, const PointCloud& target,
                                          const FeatureHistograms& source_features,
                                          const FeatureHistograms& target_features,
                                          const RansacOptions& options, const Progress& progress) {
  check_options(options);
  const bool check_normals = options.max_normal_angle_deg > 0;
  if (check_normals && (source.normals.size() != source.size() || target.normals.empty())) {
    throw InvalidArgument(source.normals.empty() ? "source.normals" : "target.normals",
                          "are needed for the normal check (features.normals computes them)");
  }
  const std::vector<Eigen::Vector3f> src = rd::finite_points_of(source, "source");
  const std::vector<Eigen::Vector3f> dst = rd::finite_points_of(target, "target");
  const std::vector<FeatureCorrespondence> pairs =
      rd::usable_matches(source, target, source_features, target_features, options.mutual);
  const Matches m = gather(source, target, pairs, check_normals);
  const KdTree tree(dst);
  const double d = options.max_correspondence_distance;
  const double min_cos = std::cos(options.max_normal_angle_deg * M_PI / 180);

  const auto try_one = [&](std::size_t, rd::IterationRandom& random, std::size_t bound) {
    rd::Hypothesis h;
    std::array<std::size_t, 3> s{};
    s[0] = random.below(m.from.size());
    do s[1] = random.below(m.from.size());
    while (s[1] == s[0]);
    do s[2] = random.below(m.from.size());
    while (s[2] == s[0] || s[2] == s[1]);
    if (!edges_agree(m, s, options.edge_similarity)) return h;
    const std::array<Eigen::Vector3f, 3> a{m.from[s[0]], m.from[s[1]], m.from[s[2]]};
    const std::array<Eigen::Vector3f, 3> b{m.to[s[0]], m.to[s[1]], m.to[s[2]]};
    SimilarityEstimate e;
    try {
      e = estimate_similarity(a, b, {}, {.with_scale = false});
    } catch (const InvalidArgument&) {
      return h;  // degenerate sample
    }
    for (int k = 0; k < 3; ++k) {
      if (!((e.transform.apply(a[k].cast<double>()) - b[k].cast<double>()).norm() <= d)) return h;
    }
    if (check_normals && !normals_agree(m, s, e.transform.rotation, min_cos)) return h;
    const rd::Score score = rd::score_transform(src, tree, e.transform, d, bound);
    if (!score.complete) return h;
    h.transform = e.transform;
    h.inliers = score.inliers;
    h.rmse = score.rmse;
    h.found = score.inliers >= 3;
    return h;
  };
  // The stopping rule's inlier ratio: of the matches, since samples are drawn from them.
  const auto match_ratio = [&](const rd::Hypothesis& h) {
    std::size_t in = 0;
    for (std::size_t k = 0; k < m.from.size(); ++k) {
      in += (h.transform.apply(m.from[k].cast<double>()) - m.to[k].cast<double>()).norm() <= d;
    }
    return static_cast<double>(in) / static_cast<double>(m.from.size());
  };
  const rd::LoopResult loop = rd::run_ransac_rounds(
      options.max_iterations, options.confidence, options.seed, 3, try_one, match_ratio, progress);
  GlobalResult r;
  r.correspondences = pairs.size();
  r.iterations = loop.iterations;
  if (!loop.best.found) return r;
  // Refit on the inliers until they stop changing: ICP at the inlier distance.
  const SimilarityTransform best =
      rd::polish(src, dst, loop.best.transform, d, options.refine_iterations);
  GlobalResult out = rd::finish(src, tree, best, d);
  out.correspondences = r.correspondences;
  out.iterations = r.iterations;
  return out;
}

}  // namespace cloudforge
