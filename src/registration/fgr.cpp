// Fast Global Registration (Zhou, Park and Koltun, "Fast Global Registration", ECCV 2016):
// reciprocal FPFH matches pruned by the tuple test, then a robust objective with the Geman-McClure
// loss rho(r) = mu r^2 / (mu + r^2), optimised through its line process (weights
// (mu / (mu + r^2))^2) by Gauss-Newton on a twist, mu shrinking step by step (graduated
// non-convexity) from the clouds' diameter squared to the inlier distance squared.
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/global.hpp"
#include "registration/global_common.hpp"
#include "registration/ransac_loop.hpp"

namespace cloudforge {
namespace {

namespace rd = registration::detail;

void check_options(const FgrOptions& o) {
  rd::check_distance(o.max_correspondence_distance, "max_correspondence_distance");
  if (o.iterations == 0) throw InvalidArgument("iterations", "must be > 0");
  if (!(o.division_factor > 1) || !std::isfinite(o.division_factor)) {
    throw InvalidArgument("division_factor", "must be finite and > 1");
  }
  if (!(o.tuple_scale > 0 && o.tuple_scale < 1)) {
    throw InvalidArgument("tuple_scale", "must be in (0, 1)");
  }
  if (o.max_tuples == 0) throw InvalidArgument("max_tuples", "must be > 0");
}

struct Pair {
  Eigen::Vector3d p, q;  // source point, target point
};

// The tuple test: random triples of matches whose three edge lengths agree between the clouds
// within tuple_scale; the matches of the accepted triples, each once, in match order.
std::vector<Pair> tuple_test(const PointCloud& source, const PointCloud& target,
                             const std::vector<FeatureCorrespondence>& matches,
                             const FgrOptions& o) {
  const std::size_t n = matches.size();
  std::vector<char> kept(n, 0);
  rd::IterationRandom random(o.seed, 0);
  const std::size_t trials = 100 * n;
  const auto point = [&](std::size_t k, bool from) {
    return (from ? source.points[matches[k].source] : target.points[matches[k].target])
        .cast<double>();
  };
  std::size_t tuples = 0;
  for (std::size_t t = 0; t < trials && tuples < o.max_tuples; ++t) {
    const std::size_t s[3] = {random.below(n), random.below(n), random.below(n)};
    if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) continue;
    bool ok = true;
    for (int a = 0; a < 3 && ok; ++a) {
      const int b = (a + 1) % 3;
      const double ls = (point(s[a], true) - point(s[b], true)).norm();
      const double lt = (point(s[a], false) - point(s[b], false)).norm();
      ok = ls > 0 && lt > 0 && ls > o.tuple_scale * lt && lt > o.tuple_scale * ls;
    }
    if (!ok) continue;
    for (std::size_t k : s) kept[k] = 1;
    ++tuples;
  }
  std::vector<Pair> out;
  for (std::size_t k = 0; k < n; ++k) {
    if (kept[k]) out.push_back({point(k, true), point(k, false)});
  }
  return out;
}

double diagonal(const std::vector<Eigen::Vector3f>& points) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p.cast<double>());
  return box.diagonal().norm();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace

GlobalResult estimate_fgr(const PointCloud& source, const PointCloud& target,
                          const FeatureHistograms& source_features,
                          const FeatureHistograms& target_features, const FgrOptions& options,
                          const Progress& progress) {
  check_options(options);
  const std::vector<Eigen::Vector3f> src = rd::finite_points_of(source, "source");
  const std::vector<Eigen::Vector3f> dst = rd::finite_points_of(target, "target");
  const std::vector<FeatureCorrespondence> matches =
      rd::usable_matches(source, target, source_features, target_features, options.mutual);
  std::vector<Pair> pairs = tuple_test(source, target, matches, options);
  GlobalResult none;
  none.correspondences = pairs.size();
  if (pairs.size() < 3) return none;  // flagged: the tests left too few matches

  // Centre both sides for conditioning: solve q - cq ~ R (p - cp) + t.
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cq = Eigen::Vector3d::Zero();
  for (const auto& x : pairs) {
    cp += x.p;
    cq += x.q;
  }
  cp /= static_cast<double>(pairs.size());
  cq /= static_cast<double>(pairs.size());
  for (auto& x : pairs) {
    x.p -= cp;
    x.q -= cq;
  }
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  const double floor = options.max_correspondence_distance;
  double scale = std::max({diagonal(src), diagonal(dst), floor});
  std::size_t steps = 0;
  for (std::size_t it = 0; it < options.iterations; ++it) {
    progress.check_cancelled();
    if (it > 0 && it % 4 == 0) scale = std::max(floor, scale / options.division_factor);
    const double mu = scale * scale;
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& x : pairs) {
      const Eigen::Vector3d moved = rotation * x.p + translation;
      const Eigen::Vector3d r = moved - x.q;
      const double l = mu / (mu + r.squaredNorm());
      const double w = l * l;  // the line process's optimum for the current residual
      Eigen::Matrix<double, 3, 6> j;
      j << -skew(moved), Eigen::Matrix3d::Identity();  // d(moved) / d(omega, v)
      h += w * j.transpose() * j;
      g += w * j.transpose() * r;
    }
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(h);
    if (solve.info() != Eigen::Success || !(solve.rcond() > 1e-12)) break;
    const Eigen::Matrix<double, 6, 1> xi = -solve.solve(g);
    if (!xi.allFinite()) break;
    const Eigen::Vector3d omega = xi.head<3>();
    const Eigen::Matrix3d step = omega.norm() > 0
                                     ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).matrix()
                                     : Eigen::Matrix3d::Identity();
    rotation = step * rotation;
    translation = step * translation + xi.tail<3>();
    steps = it + 1;
    progress.update(static_cast<double>(it + 1) / static_cast<double>(options.iterations), "fgr");
  }
  if (steps == 0) return none;
  // Re-orthonormalise (many small rotations multiplied) and undo the centring.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  SimilarityTransform t;
  t.rotation = svd.matrixU() * svd.matrixV().transpose();
  t.translation = cq + translation - t.rotation * cp;
  const double d = options.max_correspondence_distance;
  const KdTree tree(dst);
  GlobalResult r = rd::finish(src, tree, rd::polish(src, dst, t, d, options.refine_iterations), d);
  r.correspondences = pairs.size();
  r.iterations = steps;
  return r;
}

}  // namespace cloudforge
