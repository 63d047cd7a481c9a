// ICP correspondences: nearest target point of each moved source point, rejected by distance,
// normal angle, reciprocity and trimming.
#include <algorithm>
#include <cmath>

#include "cloudforge/search/kdtree.hpp"
#include "registration/icp_steps.hpp"

namespace cloudforge::registration::detail {
namespace {

std::vector<Eigen::Vector3f> moved_points(const IcpCloud& source, const SimilarityTransform& t) {
  std::vector<Eigen::Vector3f> moved(source.points.size());
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved[i] = t.apply(source.points[i].cast<double>()).cast<float>();
  }
  return moved;
}

// The distance limit of trimming: the closest kept_fraction of all source points, ties kept.
double trimmed_limit(const std::vector<double>& d2, double kept_fraction) {
  std::vector<double> sorted = d2;
  const std::size_t keep = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::floor(kept_fraction * static_cast<double>(d2.size()))));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(keep - 1),
                   sorted.end());
  return sorted[keep - 1];
}

}  // namespace

Pairs correspond(const IcpCloud& source, const SimilarityTransform& t, const IcpCloud& target,
                 double max_distance, const IcpOptions& o) {
  const std::vector<Eigen::Vector3f> moved = moved_points(source, t);
  // Bounded by the distance: a far source point (a coarse level's bad start) prunes at once.
  const NeighborLists nearest =
      target.tree->search_all(moved, Neighborhood::hybrid(1, static_cast<float>(max_distance)));
  std::vector<double> d2(moved.size());
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const auto n = nearest.of(i);
    d2[i] = n.empty() ? INFINITY : n[0].squared_distance;
  }
  double limit = max_distance * max_distance;
  if (o.kept_fraction < 1) limit = std::min(limit, trimmed_limit(d2, o.kept_fraction));
  std::unique_ptr<KdTree> back;
  if (o.reciprocal) back = std::make_unique<KdTree>(moved);
  const double min_cos = std::cos(o.max_normal_angle_deg * M_PI / 180);
  const bool check_normals = o.max_normal_angle_deg < 180;
  std::vector<Neighbor> hood;
  Pairs p;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    if (!(d2[i] <= limit)) continue;
    const std::size_t j = nearest.of(i)[0].index;
    if (check_normals) {
      const Eigen::Vector3d np = t.rotation * source.normals[i].cast<double>();
      if (np.dot(target.normals[j].cast<double>()) < min_cos) continue;
    }
    if (back) {
      back->knn(target.points[j], 1, hood);
      if (hood.empty() || hood[0].index != i) continue;
    }
    p.source.push_back(i);
    p.target.push_back(j);
    p.distance.push_back(std::sqrt(d2[i]));
  }
  return p;
}

}  // namespace cloudforge::registration::detail
