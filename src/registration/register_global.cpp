// The one-call global registration: downsample, normals, FPFH, search.
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/registration/global.hpp"

namespace cloudforge {
namespace {

// Open3D's tutorial scales (normals 2, features 5, distance 1.5 voxels) relate everything to the
// voxel; 40 voxels across the larger cloud keep a few thousand points on a scan.
constexpr double kVoxelsAcross = 40;

void check_factor(double v, const std::string& which) {
  if (!(v > 0) || !std::isfinite(v)) throw InvalidArgument(which, "must be finite and > 0 voxels");
}

double finite_diagonal(const PointCloud& cloud, const std::string& which) {
  Eigen::AlignedBox3d box;
  for (const auto& p : cloud.points) {
    if (is_finite(p)) box.extend(p.cast<double>());
  }
  if (box.isEmpty()) throw InvalidArgument(which, "has no finite points");
  return box.diagonal().norm();
}

// Downsampled, with normals (oriented as asked) and FPFH.
struct Prepared {
  PointCloud cloud;
  FeatureHistograms features;
};

Prepared prepare(const PointCloud& input, double voxel, const GlobalOptions& o,
                 const Progress& progress) {
  Prepared p;
  p.cloud = voxel_downsample(input, {.voxel_size = static_cast<float>(voxel)});
  progress.check_cancelled();
  NormalOptions normals;
  normals.neighborhood = Neighborhood::hybrid(30, static_cast<float>(o.normal_radius * voxel));
  normals.orient = o.orient;
  add_normals(p.cloud, normals);
  progress.check_cancelled();
  p.features = estimate_fpfh(p.cloud, {.neighborhood = Neighborhood::hybrid(
                                           100, static_cast<float>(o.feature_radius * voxel))});
  return p;
}

}  // namespace

GlobalResult register_global(const PointCloud& source, const PointCloud& target,
                             const GlobalOptions& options, const Progress& progress) {
  if (!(options.voxel_size >= 0) || !std::isfinite(options.voxel_size)) {
    throw InvalidArgument("voxel_size", "must be a finite size >= 0 metres (0: automatic)");
  }
  check_factor(options.normal_radius, "normal_radius");
  check_factor(options.feature_radius, "feature_radius");
  check_factor(options.max_distance, "max_distance");
  if (name_of<GlobalMethod>(kGlobalMethodNames, options.method).empty()) {
    throw InvalidArgument("method", "is not a known global method");
  }
  const double diagonal =
      std::max(finite_diagonal(source, "source"), finite_diagonal(target, "target"));
  const double voxel = options.voxel_size > 0 ? options.voxel_size : diagonal / kVoxelsAcross;
  if (!(voxel > 0)) {
    throw InvalidArgument("voxel_size", "cannot be derived: the clouds have no extent");
  }
  const Prepared s = prepare(source, voxel, options, progress);
  const Prepared t = prepare(target, voxel, options, progress);
  const double distance = options.max_distance * voxel;
  if (options.method == GlobalMethod::Fgr) {
    FgrOptions fgr = options.fgr;
    fgr.max_correspondence_distance = distance;
    return estimate_fgr(s.cloud, t.cloud, s.features, t.features, fgr, progress);
  }
  RansacOptions ransac = options.ransac;
  ransac.max_correspondence_distance = distance;
  return estimate_ransac_prerejective(s.cloud, t.cloud, s.features, t.features, ransac, progress);
}

}  // namespace cloudforge
