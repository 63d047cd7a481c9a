#include "cloudforge/registration/fuse.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/search/voxel_hash.hpp"

namespace cloudforge {
namespace {

void check_input(std::span<const PointCloud> scans, std::span<const Eigen::Isometry3d> poses,
                 const FuseOptions& o) {
  if (scans.size() != poses.size()) {
    throw InvalidArgument("poses", "has " + std::to_string(poses.size()) + " poses for " +
                                       std::to_string(scans.size()) + " scans");
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (auto why = not_rigid(poses[i].matrix())) {
      throw InvalidArgument("poses[" + std::to_string(i) + "]", "is not rigid: " + *why);
    }
  }
  if (!(o.voxel_size > 0) || !std::isfinite(o.voxel_size)) {
    throw InvalidArgument("voxel_size", "must be a finite size > 0 metres");
  }
}

// Every scan in world coordinates, in order, without the extra fields fusion drops.
PointCloud moved_scans(std::span<const PointCloud> scans, std::span<const Eigen::Isometry3d> poses,
                       std::vector<std::uint32_t>& scan_of) {
  std::vector<PointCloud> moved(scans.begin(), scans.end());
  std::vector<const PointCloud*> pointers;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved[i].extra.clear();
    transform_in_place(moved[i], poses[i]);
    scan_of.insert(scan_of.end(), moved[i].size(), static_cast<std::uint32_t>(i));
    pointers.push_back(&moved[i]);
  }
  return concatenate(pointers);
}

// The scan most of `members` come from, ties to the lower index.
std::uint32_t majority_scan(std::span<const std::uint32_t> members,
                            const std::vector<std::uint32_t>& scan_of,
                            std::vector<std::uint32_t>& counts) {
  std::uint32_t best = scan_of[members[0]];
  for (std::uint32_t m : members) {
    const std::uint32_t s = scan_of[m];
    const std::uint32_t c = ++counts[s];
    if (c > counts[best] || (c == counts[best] && s < best)) best = s;
  }
  for (std::uint32_t m : members) counts[scan_of[m]] = 0;
  return best;
}

}  // namespace

PointCloud fuse_scans(std::span<const PointCloud> scans, std::span<const Eigen::Isometry3d> poses,
                      const FuseOptions& options) {
  check_input(scans, poses, options);
  std::vector<std::uint32_t> scan_of;
  const PointCloud all = moved_scans(scans, poses, scan_of);
  const VoxelHashGrid grid(all.points,
                           {.voxel_size = options.voxel_size, .origin = Eigen::Vector3f::Zero()});
  const std::size_t voxels = grid.voxel_count();

  PointCloud out;
  out.origin = all.origin;
  out.points.resize(voxels);
  if (all.has_normals()) out.normals.resize(voxels);
  if (all.has_colors()) out.colors.resize(voxels);
  if (all.has_intensity()) out.intensity.resize(voxels);
  auto scan_field = out.extra.add("scan", ScalarType::UInt32, 1, voxels).as<std::uint32_t>();
  // Each voxel is computed alone, so the split over threads cannot change a bit.
  parallel_for(voxels, 1024, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> counts(scans.size(), 0);
    for (std::size_t v = b; v < e; ++v) {
      const auto members = grid.points_of(v);
      const double inv = 1.0 / static_cast<double>(members.size());
      Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(),
                      c = Eigen::Vector3d::Zero();
      double intensity = 0;
      std::size_t intensities = 0;
      for (std::uint32_t m : members) {
        p += all.points[m].cast<double>();
        if (all.has_normals() && is_finite(all.normals[m])) n += all.normals[m].cast<double>();
        if (all.has_colors())
          c += Eigen::Vector3d(all.colors[m].r, all.colors[m].g, all.colors[m].b);
        if (all.has_intensity() && std::isfinite(all.intensity[m])) {
          intensity += all.intensity[m];
          ++intensities;
        }
      }
      out.points[v] = (p * inv).cast<float>();
      if (all.has_normals()) {
        const double length = n.norm();
        out.normals[v] = length > 0 ? Eigen::Vector3f((n / length).cast<float>())
                                    : Eigen::Vector3f::Constant(std::nanf(""));
      }
      if (all.has_colors()) {
        const Eigen::Vector3d mean = (c * inv).array().round();
        out.colors[v] = {static_cast<std::uint8_t>(mean.x()), static_cast<std::uint8_t>(mean.y()),
                         static_cast<std::uint8_t>(mean.z())};
      }
      if (all.has_intensity()) {
        out.intensity[v] = intensities > 0
                               ? static_cast<float>(intensity / static_cast<double>(intensities))
                               : std::nanf("");
      }
      scan_field[v] = majority_scan(members, scan_of, counts);
    }
  });
  return out;
}

}  // namespace cloudforge
