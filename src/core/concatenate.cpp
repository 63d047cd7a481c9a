#include "cloudforge/core/concatenate.hpp"

#include "cloudforge/core/global_shift.hpp"

#include <cstring>
#include <limits>

namespace cloudforge {
namespace {

template <typename T, typename Member>
void append_if_all(std::span<const PointCloud* const> clouds, Member member, std::vector<T>& out) {
  for (const PointCloud* c : clouds) {
    if ((c->*member).empty() && !c->empty()) return;
  }
  for (const PointCloud* c : clouds) {
    const auto& v = c->*member;
    out.insert(out.end(), v.begin(), v.end());
  }
}

bool all_have(std::span<const PointCloud* const> clouds, const std::string& name,
              const Attribute& a) {
  for (const PointCloud* c : clouds) {
    const Attribute* other = c->extra.find(name);
    if (other == nullptr || other->type != a.type || other->count != a.count) return false;
  }
  return true;
}

// Re-expresses, in double, the points of every cloud whose origin differs from the first's.
// Returns how many re-expressed points land beyond the shift threshold, where float32 loses
// millimetres (clouds far apart, e.g. a local scan merged with a UTM one).
std::size_t rebase_points(std::span<const PointCloud* const> clouds,
                          std::vector<Eigen::Vector3f>& points) {
  std::size_t at = 0, far = 0;
  for (const PointCloud* c : clouds) {
    const Eigen::Vector3d offset = c->origin - clouds.front()->origin;
    if (offset != Eigen::Vector3d::Zero()) {
      for (std::size_t i = 0; i < c->size(); ++i) {
        const Eigen::Vector3d p = offset + c->points[i].cast<double>();
        points[at + i] = p.cast<float>();
        far += p.cwiseAbs().maxCoeff() > kGlobalShiftThreshold ? 1 : 0;
      }
    }
    at += c->size();
  }
  return far;
}

// Appends `v` when the cloud has the array, else `n` copies of `fill`; true when it filled.
template <typename T>
bool append_or_fill(const std::vector<T>& v, std::size_t n, const T& fill, std::vector<T>& out) {
  if (v.size() == n) {
    out.insert(out.end(), v.begin(), v.end());
    return false;
  }
  out.insert(out.end(), n, fill);
  return n > 0;
}

template <typename T, typename Member>
void merge_array(std::span<const PointCloud* const> clouds, Member member, const T& fill,
                 const std::string& name, const std::string& filled_with, MergeResult& r) {
  bool any = false;
  for (const PointCloud* c : clouds) any = any || !(c->*member).empty();
  if (!any) return;
  std::size_t filled = 0;
  for (const PointCloud* c : clouds)
    filled += append_or_fill(c->*member, c->size(), fill, r.cloud.*member);
  if (filled > 0) {
    r.notes.push_back(name + ": filled with " + filled_with + " for " + std::to_string(filled) +
                      " input(s) without it");
  }
}

}  // namespace

MergeResult merge_clouds(std::span<const PointCloud* const> clouds) {
  MergeResult r;
  if (clouds.empty()) return r;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const PointCloud* c : clouds)
    r.cloud.points.insert(r.cloud.points.end(), c->points.begin(), c->points.end());
  // Into the first cloud's global shift.
  if (const std::size_t far = rebase_points(clouds, r.cloud.points); far > 0) {
    r.notes.push_back(std::to_string(far) +
                      " points lie over 100 km from the first input's origin: float32 keeps "
                      "only centimetres there (clouds of different sites merged?)");
  }
  r.cloud.origin = clouds.front()->origin;
  merge_array(clouds, &PointCloud::normals, Eigen::Vector3f(nan, nan, nan), "normals", "NaN", r);
  merge_array(clouds, &PointCloud::colors, Rgb8{0, 0, 0}, "colors", "black", r);
  merge_array(clouds, &PointCloud::intensity, nan, "intensity", "NaN", r);
  // Extra fields in order of first appearance; the first input's declaration decides the type.
  std::vector<std::pair<std::string, const Attribute*>> fields;
  for (const PointCloud* c : clouds) {
    for (const auto& entry : c->extra) {
      bool seen = false;
      for (const auto& f : fields) seen = seen || f.first == entry.name;
      if (!seen) fields.emplace_back(entry.name, &entry.attribute);
    }
  }
  for (const auto& [name, first] : fields) {
    bool compatible = true;
    std::size_t missing = 0;
    for (const PointCloud* c : clouds) {
      const Attribute* a = c->extra.find(name);
      if (a == nullptr)
        missing += c->empty() ? 0 : 1;
      else if (a->type != first->type || a->count != first->count)
        compatible = false;
    }
    if (!compatible) {
      r.notes.push_back(name + ": dropped, its type or count differs between the inputs");
      continue;
    }
    Attribute& out = r.cloud.extra.add(name, first->type, first->count, 0);
    const bool floating = is_floating(first->type);
    for (const PointCloud* c : clouds) {
      if (const Attribute* a = c->extra.find(name)) {
        out.bytes.insert(out.bytes.end(), a->bytes.begin(), a->bytes.end());
        continue;
      }
      const std::size_t start = out.bytes.size() / out.element_stride();
      out.bytes.resize(out.bytes.size() + c->size() * out.element_stride(), std::byte{0});
      if (!floating) continue;  // integer fields (labels) are filled with 0
      for (std::size_t i = start; i < start + c->size(); ++i) {
        for (std::size_t k = 0; k < out.count; ++k)
          out.set(i, k, std::numeric_limits<double>::quiet_NaN());
      }
    }
    if (missing > 0) {
      r.notes.push_back(name + ": filled with " + std::string(floating ? "NaN" : "0") + " for " +
                        std::to_string(missing) + " input(s) without it");
    }
  }
  r.cloud.sensor_pose = clouds.front()->sensor_pose;
  r.cloud.set_unorganized();
  return r;
}

MeshMergeResult merge_meshes(std::span<const TriangleMesh* const> meshes) {
  MeshMergeResult r;
  std::vector<PointCloud> vertices;
  vertices.reserve(meshes.size());
  for (const TriangleMesh* m : meshes) vertices.push_back(m->to_point_cloud());
  std::vector<const PointCloud*> pointers;
  for (const PointCloud& v : vertices) pointers.push_back(&v);
  MergeResult merged = merge_clouds(pointers);
  r.notes = std::move(merged.notes);
  bool uvs = true;
  std::size_t offset = 0;
  for (const TriangleMesh* m : meshes) {
    uvs = uvs && (m->triangles.empty() || m->triangle_uvs.size() == 3 * m->triangles.size());
    for (const Triangle& t : m->triangles) {
      r.mesh.triangles.push_back({static_cast<std::uint32_t>(t[0] + offset),
                                  static_cast<std::uint32_t>(t[1] + offset),
                                  static_cast<std::uint32_t>(t[2] + offset)});
    }
    offset += m->vertices.size();
  }
  bool any_uvs = false;
  for (const TriangleMesh* m : meshes) any_uvs = any_uvs || !m->triangle_uvs.empty();
  if (uvs && any_uvs) {
    for (const TriangleMesh* m : meshes)
      r.mesh.triangle_uvs.insert(r.mesh.triangle_uvs.end(), m->triangle_uvs.begin(),
                                 m->triangle_uvs.end());
  } else if (any_uvs) {
    r.notes.push_back("uvs: dropped, not every mesh has them");
  }
  r.mesh.vertices = std::move(merged.cloud.points);
  r.mesh.vertex_normals = std::move(merged.cloud.normals);
  r.mesh.vertex_colors = std::move(merged.cloud.colors);
  r.mesh.vertex_extra = std::move(merged.cloud.extra);
  return r;
}

PointCloud concatenate(std::span<const PointCloud* const> clouds) {
  PointCloud out;
  if (clouds.empty()) return out;
  append_if_all(clouds, &PointCloud::points, out.points);
  rebase_points(clouds, out.points);
  out.origin = clouds.front()->origin;
  append_if_all(clouds, &PointCloud::normals, out.normals);
  append_if_all(clouds, &PointCloud::colors, out.colors);
  append_if_all(clouds, &PointCloud::intensity, out.intensity);
  if (out.normals.size() != out.points.size()) out.normals.clear();
  if (out.colors.size() != out.points.size()) out.colors.clear();
  if (out.intensity.size() != out.points.size()) out.intensity.clear();
  for (const auto& entry : clouds.front()->extra) {
    if (!all_have(clouds, entry.name, entry.attribute)) continue;
    Attribute& a = out.extra.add(entry.name, entry.attribute.type, entry.attribute.count, 0);
    for (const PointCloud* c : clouds) {
      const auto& bytes = c->extra.find(entry.name)->bytes;
      a.bytes.insert(a.bytes.end(), bytes.begin(), bytes.end());
    }
  }
  out.sensor_pose = clouds.front()->sensor_pose;
  out.set_unorganized();
  return out;
}

}  // namespace cloudforge
