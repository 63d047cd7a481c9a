#include "cloudforge/registration/icp.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/similarity.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {
namespace {

void check_options(const IcpOptions& o) {
  if (!(o.max_correspondence_distance > 0) || !std::isfinite(o.max_correspondence_distance)) {
    throw InvalidArgument("max_correspondence_distance", "must be a finite distance > 0 metres");
  }
  if (!(o.kept_fraction > 0 && o.kept_fraction <= 1)) {
    throw InvalidArgument("kept_fraction", "must be in (0, 1]");
  }
  if (!(o.min_step >= 0) || !std::isfinite(o.min_step)) {
    throw InvalidArgument("min_step", "must be a finite distance >= 0 metres");
  }
}

std::vector<Eigen::Vector3f> finite_points(const PointCloud& c, const std::string& which) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : c.points) {
    if (is_finite(p)) out.push_back(p);
  }
  if (out.size() < 3) {
    throw InvalidArgument(which,
                          "needs at least 3 finite points, has " + std::to_string(out.size()));
  }
  return out;
}

// The pairs one step uses: source index -> target point, and their distances.
struct Pairs {
  std::vector<Eigen::Vector3f> source, target;
  std::vector<double> distance;
};

Pairs correspond(const std::vector<Eigen::Vector3f>& source, const SimilarityTransform& t,
                 const std::vector<Eigen::Vector3f>& target, const KdTree& tree,
                 const IcpOptions& o) {
  std::vector<Eigen::Vector3f> moved(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) {
    moved[i] = t.apply(source[i].cast<double>()).cast<float>();
  }
  const NeighborLists nearest = tree.search_all(moved, Neighborhood::knn(1));
  const double max2 = o.max_correspondence_distance * o.max_correspondence_distance;
  std::vector<double> d2;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const auto n = nearest.of(i);
    d2.push_back(n.empty() ? INFINITY : n[0].squared_distance);
  }
  // Trimming: the closest kept_fraction of all pairs, ties kept together.
  double limit = max2;
  if (o.kept_fraction < 1) {
    std::vector<double> sorted = d2;
    const std::size_t keep = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::floor(o.kept_fraction * static_cast<double>(d2.size()))));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(keep - 1),
                     sorted.end());
    limit = std::min(limit, sorted[keep - 1]);
  }
  Pairs p;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (!(d2[i] <= limit)) continue;
    p.source.push_back(source[i]);
    p.target.push_back(target[nearest.of(i)[0].index]);
    p.distance.push_back(std::sqrt(d2[i]));
  }
  return p;
}

// How far a step moves the source: the largest motion of its bounding box's corners.
double step_size(const SimilarityTransform& a, const SimilarityTransform& b,
                 const Eigen::AlignedBox3d& box) {
  double most = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    most = std::max(most, (a.apply(corner) - b.apply(corner)).norm());
  }
  return most;
}

void score(IcpResult& r, const Pairs& p, std::size_t finite) {
  r.correspondences = p.source.size();
  r.fitness = static_cast<double>(p.source.size()) / static_cast<double>(finite);
  double sum = 0;
  for (double d : p.distance) sum += d * d;
  r.inlier_rmse = p.distance.empty() ? 0 : std::sqrt(sum / static_cast<double>(p.distance.size()));
}

}  // namespace

IcpResult estimate_icp(const PointCloud& source, const PointCloud& target,
                       const IcpOptions& options, const Progress& progress) {
  check_options(options);
  const std::vector<Eigen::Vector3f> src = finite_points(source, "source");
  const std::vector<Eigen::Vector3f> dst = finite_points(target, "target");
  const KdTree tree(dst);
  Eigen::AlignedBox3d box;
  for (const auto& p : src) box.extend(p.cast<double>());
  IcpResult r;
  r.transform = options.initial;
  for (std::size_t it = 0; it < options.max_iterations; ++it) {
    progress.check_cancelled();
    const Pairs pairs = correspond(src, r.transform, dst, tree, options);
    if (pairs.source.size() < 3) break;  // flagged: not converged
    SimilarityEstimate step;
    try {
      step =
          estimate_similarity(pairs.source, pairs.target, {}, {.with_scale = options.with_scale});
    } catch (const InvalidArgument&) {
      break;  // degenerate pairs (all on a line): stop, flagged
    }
    const double moved = step_size(step.transform, r.transform, box);
    r.transform = step.transform;
    r.iterations = it + 1;
    progress.update(static_cast<double>(it + 1) / static_cast<double>(options.max_iterations),
                    "icp");
    if (moved <= options.min_step) {
      r.converged = true;
      break;
    }
  }
  score(r, correspond(src, r.transform, dst, tree, options), src.size());
  return r;
}

}  // namespace cloudforge
