#include "cloudforge/stats/compare.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"

namespace cloudforge {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_side(const ShapeRef& s, const std::string& name) {
  if ((s.cloud == nullptr) == (s.mesh == nullptr)) {
    throw InvalidArgument(name, "must be exactly one of a cloud and a mesh");
  }
  if (s.cloud) {
    const bool any = std::any_of(s.cloud->points.begin(), s.cloud->points.end(),
                                 [](const Eigen::Vector3f& p) { return is_finite(p); });
    if (!any) throw InvalidArgument(name, "has no finite points");
  }
}

Eigen::AlignedBox3d box_of(const ShapeRef& s) {
  Eigen::AlignedBox3d box;
  if (s.cloud) {
    for (const auto& p : s.cloud->points) {
      if (is_finite(p)) box.extend(s.cloud->origin + p.cast<double>());
    }
  } else {
    for (const auto& v : s.mesh->vertices) {
      if (v.allFinite()) box.extend(v.cast<double>());
    }
  }
  return box;
}

// The side distances are measured to: the nearest surface point of a mesh (exact, BVH) or the
// nearest point of a cloud (kd-tree on its local floats, queried relative to its origin).
class Target {
 public:
  explicit Target(const ShapeRef& s) : cloud_(s.cloud) {
    if (s.mesh) {
      bvh_.emplace(*s.mesh);
      face_normals_.reserve(s.mesh->triangles.size());
      for (const auto& t : s.mesh->triangles) {
        const Eigen::Vector3d a = s.mesh->vertices[t[0]].cast<double>();
        const Eigen::Vector3d n = (s.mesh->vertices[t[1]].cast<double>() - a)
                                      .cross(s.mesh->vertices[t[2]].cast<double>() - a);
        face_normals_.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized())
                                             : Eigen::Vector3d::Constant(kNaN));
      }
    } else {
      tree_ = std::make_unique<KdTree>(s.cloud->points);
    }
  }

  // Distance from world point p to the side, and the side's unit normal there (NaN if none).
  std::pair<double, Eigen::Vector3d> nearest(const Eigen::Vector3d& p) const {
    if (bvh_) {
      const ClosestPoint c = bvh_->closest_point(p);
      return {std::sqrt(c.squared_distance), face_normals_[c.triangle]};
    }
    thread_local std::vector<Neighbor> hood;
    tree_->knn((p - cloud_->origin).cast<float>(), 1, hood);
    const std::size_t j = hood[0].index;
    const double d = (cloud_->origin + cloud_->points[j].cast<double>() - p).norm();
    const bool normal = cloud_->has_normals() && is_finite(cloud_->normals[j]);
    return {d, normal ? Eigen::Vector3d(cloud_->normals[j].cast<double>().normalized())
                      : Eigen::Vector3d::Constant(kNaN)};
  }

 private:
  const PointCloud* cloud_;
  std::optional<TriangleBvh> bvh_;
  std::vector<Eigen::Vector3d> face_normals_;
  std::unique_ptr<KdTree> tree_;
};

DirectedDistance directed(const PointCloud& from, bool sampled, const Target& to,
                          double threshold) {
  DirectedDistance out;
  out.sampled = sampled;
  out.distances.assign(from.size(), kNaN);
  std::vector<double> agreement(from.size(), kNaN);
  const bool normals = from.has_normals();
  parallel_for(from.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!is_finite(from.points[i])) continue;
      const auto [d, n] = to.nearest(from.origin + from.points[i].cast<double>());
      out.distances[i] = d;
      if (normals && is_finite(from.normals[i]) && n.allFinite()) {
        agreement[i] = std::abs(n.dot(from.normals[i].cast<double>().normalized()));
      }
    }
  });
  out.summary = summarize_distances(out.distances);
  std::size_t within = 0, agreeing = 0;
  double agreement_sum = 0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    within += out.distances[i] <= threshold;
    if (std::isfinite(agreement[i])) agreement_sum += agreement[i], ++agreeing;
  }
  out.within_threshold = static_cast<double>(within) /
                         static_cast<double>(std::max<std::size_t>(1, out.summary.count));
  if (agreeing > 0) out.normal_consistency = agreement_sum / static_cast<double>(agreeing);
  return out;
}

// A side's own points: a cloud as it is, a mesh's surface samples.
struct SidePoints {
  PointCloud samples;
  const PointCloud* points = nullptr;
};

SidePoints points_of(const ShapeRef& s, const CompareOptions& o) {
  SidePoints out;
  if (s.cloud) {
    out.points = s.cloud;
  } else {
    out.samples = sample_mesh_surface(*s.mesh, o.mesh_samples, o.seed);
    out.points = &out.samples;
  }
  return out;
}

}  // namespace

Comparison compare_shapes(const ShapeRef& a, const ShapeRef& b, const CompareOptions& o) {
  check_side(a, "a");
  check_side(b, "b");
  // Float distances between points 1e9 m out step by ~100 m: nothing left to measure (and the
  // search trees' cells overflow beyond it). Survey coordinates (UTM, ECEF) stay below 1e8 m.
  for (const auto& [side, name] : {std::pair{&a, "a"}, std::pair{&b, "b"}}) {
    const Eigen::AlignedBox3d box = box_of(*side);
    if (box.min().cwiseAbs().maxCoeff() > 1e9 || box.max().cwiseAbs().maxCoeff() > 1e9) {
      throw InvalidArgument(name,
                            "has coordinates beyond 1e9 m from the origin: move it nearer "
                            "first (a global shift)");
    }
  }
  if (o.mesh_samples == 0) throw InvalidArgument("mesh_samples", "must be > 0");
  if (!(o.threshold >= 0) || !std::isfinite(o.threshold)) {
    throw InvalidArgument("threshold", "must be a finite distance >= 0 metres");
  }
  Comparison c;
  c.threshold = o.threshold > 0
                    ? o.threshold
                    : 0.005 * std::max(box_of(a).diagonal().norm(), box_of(b).diagonal().norm());
  const SidePoints pa = points_of(a, o), pb = points_of(b, o);
  c.a_to_b = directed(*pa.points, a.mesh != nullptr, Target(b), c.threshold);
  c.b_to_a = directed(*pb.points, b.mesh != nullptr, Target(a), c.threshold);
  c.chamfer = (c.a_to_b.summary.mean + c.b_to_a.summary.mean) / 2;
  c.hausdorff = std::max(c.a_to_b.summary.max, c.b_to_a.summary.max);
  c.precision = c.a_to_b.within_threshold;
  c.recall = c.b_to_a.within_threshold;
  c.fscore = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0;
  const double na = c.a_to_b.normal_consistency, nb = c.b_to_a.normal_consistency;
  if (std::isfinite(na) && std::isfinite(nb)) {
    c.normal_consistency = (na + nb) / 2;
  } else if (std::isfinite(na) || std::isfinite(nb)) {
    c.normal_consistency = std::isfinite(na) ? na : nb;
  }
  return c;
}

std::vector<double> distances_to_shape(const PointCloud& points, const ShapeRef& to) {
  check_side(to, "to");
  const Target target(to);
  std::vector<double> out(points.size(), kNaN);
  parallel_for(points.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (is_finite(points.points[i])) {
        out[i] = target.nearest(points.origin + points.points[i].cast<double>()).first;
      }
    }
  });
  return out;
}

}  // namespace cloudforge
