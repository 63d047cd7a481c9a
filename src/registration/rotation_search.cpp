#include "registration/rotation_search.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "cloudforge/features/normals.hpp"
#include "cloudforge/filters/voxel_grid.hpp"

namespace cloudforge {

std::vector<Eigen::Matrix3d> search_rotation_set(const std::vector<double>& angles_deg,
                                                 std::size_t axes) {
  std::vector<Eigen::Matrix3d> out;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (double angle : angles_deg) {
    for (std::size_t i = 0; i < axes; ++i) {
      const double z = 1 - (2 * static_cast<double>(i) + 1) / static_cast<double>(axes);
      const double r = std::sqrt(1 - z * z), phi = golden * static_cast<double>(i);
      const Eigen::Vector3d axis(r * std::cos(phi), r * std::sin(phi), z);
      out.push_back(Eigen::AngleAxisd(angle * M_PI / 180, axis).toRotationMatrix());
    }
  }
  return out;
}

namespace registration::detail {
namespace {

Eigen::Vector3d centroid_of(const PointCloud& c) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : c.points) {
    if (!is_finite(p)) continue;
    sum += p.cast<double>();
    ++n;
  }
  return n ? Eigen::Vector3d(sum / static_cast<double>(n)) : sum;
}

// `start` with its rotation turned by `turn` about the source point `pivot`, which stays where
// `start` puts it.
SimilarityTransform turned(const SimilarityTransform& start, const Eigen::Matrix3d& turn,
                           const Eigen::Vector3d& pivot) {
  SimilarityTransform t = start;
  t.rotation = start.rotation * turn;
  t.translation = start.apply(pivot) - t.scale * t.rotation * pivot;
  return t;
}

double surface_score(const IcpResult& r) {
  return std::isfinite(r.surface_fitness) ? r.surface_fitness : r.fitness;
}

// A screen only has to tell basins apart: most of the motion happens in the first steps.
constexpr std::size_t kScreenIterations = 15;

// One screening level, downsampled (and given normals, as estimate_icp would) once for all starts.
struct ScreenLevel {
  PointCloud source, target;
  IcpLevel level;
};

ScreenLevel screen_level(const PointCloud& source, const PointCloud& target, const IcpLevel& l,
                         bool estimate_normals) {
  const VoxelGridOptions grid{.voxel_size = static_cast<float>(l.voxel_size)};
  ScreenLevel s{voxel_downsample(source, grid),
                voxel_downsample(target, grid),
                {0, l.max_correspondence_distance, std::min(l.max_iterations, kScreenIterations)}};
  for (PointCloud* c : {&s.source, &s.target}) {
    if (estimate_normals && !c->has_normals()) {
      add_normals(*c, {.neighborhood = Neighborhood::knn(20)});
    }
  }
  return s;
}

// Two results in one basin: rotations within 2 degrees and the source's centroid within the
// finest correspondence distance.
bool same_basin(const SimilarityTransform& a, const SimilarityTransform& b,
                const Eigen::Vector3d& pivot, double distance) {
  const double c = std::clamp(((a.rotation.transpose() * b.rotation).trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) < 2 * M_PI / 180 && (a.apply(pivot) - b.apply(pivot)).norm() < distance;
}

}  // namespace

SearchOutcome search_rotations(const PointCloud& source, const PointCloud& target,
                               const SimilarityTransform& start, const RotationSearch& search,
                               const Progress& progress) {
  SearchOutcome out;
  const Eigen::Vector3d pivot = centroid_of(source);
  const std::size_t n_screen = std::min<std::size_t>(2, search.levels.size());
  std::vector<ScreenLevel> screens;
  for (std::size_t l = 0; l < n_screen; ++l) {
    screens.push_back(screen_level(source, target, search.levels[l], search.icp.estimate_normals));
  }
  std::vector<std::pair<double, SimilarityTransform>> screened;
  for (std::size_t k = 0; k < search.turns.size(); ++k) {
    progress.check_cancelled();
    IcpOptions o = search.icp;
    o.initial = turned(start, search.turns[k], pivot);
    IcpResult r;
    for (const ScreenLevel& s : screens) {
      o.pyramid = {s.level};
      r = estimate_icp(s.source, s.target, o);
      o.initial = r.transform;
    }
    screened.emplace_back(surface_score(r), r.transform);
    progress.update(0.6 * static_cast<double>(k + 1) / static_cast<double>(search.turns.size()),
                    "rotation search: start " + std::to_string(k + 1) + " of " +
                        std::to_string(search.turns.size()));
  }
  out.starts = search.turns.size();
  std::stable_sort(screened.begin(), screened.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  // The best start of each basin, best basins first.
  const double finest = search.levels.back().max_correspondence_distance;
  std::vector<SimilarityTransform> basins;
  for (const auto& entry : screened) {
    if (basins.size() == search.refined) break;
    const SimilarityTransform& t = entry.second;
    const bool seen = std::any_of(basins.begin(), basins.end(), [&](const SimilarityTransform& b) {
      return same_basin(b, t, pivot, finest);
    });
    if (!seen) basins.push_back(t);
  }
  const std::vector<IcpLevel> rest(search.levels.begin() + static_cast<std::ptrdiff_t>(n_screen),
                                   search.levels.end());
  for (std::size_t k = 0; k < basins.size(); ++k) {
    progress.check_cancelled();
    IcpOptions o = search.icp;
    o.initial = basins[k];
    o.pyramid = rest.empty() ? std::vector<IcpLevel>{search.levels.back()} : rest;
    IcpResult r = estimate_icp(source, target, o);
    Trust trust = assess_registration(r, finest, search.radius, search.trust);
    progress.update(0.6 + 0.4 * static_cast<double>(k + 1) / static_cast<double>(basins.size()),
                    "rotation search: refining basin " + std::to_string(k + 1));
    if (!trust.trusted) continue;
    if (out.best && !(surface_score(r) > surface_score(*out.best))) continue;
    out.best = std::move(r);
    out.trust = std::move(trust);
  }
  return out;
}

}  // namespace registration::detail
}  // namespace cloudforge
