#include "mesh/mesh_common.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"

namespace cloudforge::mesh::detail {

void check_mesh(const TriangleMesh& mesh, std::string_view what, bool need_faces) {
  const std::string name(what);
  try {
    mesh.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(name, e.what());
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      throw InvalidArgument(name, "vertex " + std::to_string(v) + " is not finite");
    }
  }
  if (need_faces && mesh.triangles.empty()) throw InvalidArgument(name, "has no triangles");
  if (mesh.vertices.size() >= 0xffffffffu) throw InvalidArgument(name, "has too many vertices");
}

VertexFaces::VertexFaces(const TriangleMesh& mesh) : offsets(mesh.vertices.size() + 1, 0) {
  for (const Triangle& t : mesh.triangles) {
    for (std::uint32_t v : t) ++offsets[v + 1];
  }
  for (std::size_t v = 0; v + 1 < offsets.size(); ++v) offsets[v + 1] += offsets[v];
  faces.resize(offsets.back());
  std::vector<std::uint32_t> next(offsets.begin(), offsets.end() - 1);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (std::uint32_t v : mesh.triangles[f]) faces[next[v]++] = static_cast<std::uint32_t>(f);
  }
}

TriangleMesh keep_faces(const TriangleMesh& source, const std::vector<Triangle>& faces,
                        std::span<const std::uint32_t> source_faces) {
  constexpr std::uint32_t kUnused = 0xffffffffu;
  std::vector<std::uint32_t> index(source.vertices.size(), kUnused);
  for (const Triangle& t : faces) {
    for (std::uint32_t v : t) index[v] = 0;
  }
  std::vector<std::size_t> kept;
  for (std::size_t v = 0; v < index.size(); ++v) {
    if (index[v] == kUnused) continue;
    index[v] = static_cast<std::uint32_t>(kept.size());
    kept.push_back(v);
  }
  TriangleMesh out;
  out.vertices.reserve(kept.size());
  for (std::size_t v : kept) out.vertices.push_back(source.vertices[v]);
  if (!source.vertex_normals.empty()) {
    for (std::size_t v : kept) out.vertex_normals.push_back(source.vertex_normals[v]);
  }
  if (!source.vertex_colors.empty()) {
    for (std::size_t v : kept) out.vertex_colors.push_back(source.vertex_colors[v]);
  }
  out.vertex_extra = source.vertex_extra;
  out.vertex_extra.select(kept);
  out.triangles.reserve(faces.size());
  for (const Triangle& t : faces) out.triangles.push_back({index[t[0]], index[t[1]], index[t[2]]});
  if (!source.triangle_uvs.empty() && source_faces.size() == faces.size()) {
    out.triangle_uvs.reserve(3 * faces.size());
    for (std::uint32_t f : source_faces) {
      for (int c = 0; c < 3; ++c) out.triangle_uvs.push_back(source.triangle_uvs[3 * f + c]);
    }
  }
  return out;
}

namespace {

bool is_integer(ScalarType type) {
  return type != ScalarType::Float32 && type != ScalarType::Float64;
}

std::uint8_t channel(double value) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0)));
}

}  // namespace

void blend_vertex_attributes(TriangleMesh& mesh, std::uint32_t into, std::uint32_t other,
                             double t) {
  if (t <= 0) return;
  const bool copy = t >= 1;
  if (!mesh.vertex_normals.empty()) {
    auto& n = mesh.vertex_normals;
    if (copy) {
      n[into] = n[other];
    } else {
      const Eigen::Vector3f m =
          static_cast<float>(1 - t) * n[into] + static_cast<float>(t) * n[other];
      const float len = m.norm();
      n[into] = len > 0 ? Eigen::Vector3f(m / len) : n[into];
    }
  }
  if (!mesh.vertex_colors.empty()) {
    auto& c = mesh.vertex_colors;
    if (copy) {
      c[into] = c[other];
    } else {
      c[into] = {channel((1 - t) * c[into].r + t * c[other].r),
                 channel((1 - t) * c[into].g + t * c[other].g),
                 channel((1 - t) * c[into].b + t * c[other].b)};
    }
  }
  for (auto& entry : mesh.vertex_extra) {
    Attribute& a = entry.attribute;
    for (std::size_t k = 0; k < a.count; ++k) {
      double value = copy ? a.get(other, k) : (1 - t) * a.get(into, k) + t * a.get(other, k);
      if (is_integer(a.type)) value = std::round(value);
      a.set(into, k, value);
    }
  }
}

void average_vertex_attributes(const TriangleMesh& mesh, std::span<const std::uint32_t> cluster,
                               std::size_t clusters, TriangleMesh& out) {
  std::vector<double> members(clusters, 0);
  for (std::uint32_t c : cluster) members[c] += 1;
  if (!mesh.vertex_normals.empty()) {
    std::vector<Eigen::Vector3d> sum(clusters, Eigen::Vector3d::Zero());
    for (std::size_t v = 0; v < cluster.size(); ++v) {
      if (mesh.vertex_normals[v].allFinite())
        sum[cluster[v]] += mesh.vertex_normals[v].cast<double>();
    }
    out.vertex_normals.resize(clusters);
    for (std::size_t c = 0; c < clusters; ++c) {
      const double len = sum[c].norm();
      out.vertex_normals[c] = len > 0 ? Eigen::Vector3f((sum[c] / len).cast<float>())
                                      : Eigen::Vector3f::Constant(std::nanf(""));
    }
  }
  if (!mesh.vertex_colors.empty()) {
    std::vector<Eigen::Vector3d> sum(clusters, Eigen::Vector3d::Zero());
    for (std::size_t v = 0; v < cluster.size(); ++v) {
      const Rgb8 c = mesh.vertex_colors[v];
      sum[cluster[v]] += Eigen::Vector3d(c.r, c.g, c.b);
    }
    out.vertex_colors.resize(clusters);
    for (std::size_t c = 0; c < clusters; ++c) {
      const Eigen::Vector3d m = sum[c] / std::max(members[c], 1.0);
      out.vertex_colors[c] = {channel(m.x()), channel(m.y()), channel(m.z())};
    }
  }
  out.vertex_extra = AttributeMap();
  for (const auto& entry : mesh.vertex_extra) {
    const Attribute& a = entry.attribute;
    Attribute& o = out.vertex_extra.add(entry.name, a.type, a.count, clusters);
    std::vector<double> sum(clusters * a.count, 0);
    for (std::size_t v = 0; v < cluster.size(); ++v) {
      for (std::size_t k = 0; k < a.count; ++k) sum[cluster[v] * a.count + k] += a.get(v, k);
    }
    for (std::size_t c = 0; c < clusters; ++c) {
      for (std::size_t k = 0; k < a.count; ++k) {
        double value = sum[c * a.count + k] / std::max(members[c], 1.0);
        if (is_integer(a.type)) value = std::round(value);
        o.set(c, k, value);
      }
    }
  }
}

double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  const double edges = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (!(edges > 0)) return 0;
  return 2 * std::sqrt(3.0) * area_normal(a, b, c).norm() / edges;
}

}  // namespace cloudforge::mesh::detail
