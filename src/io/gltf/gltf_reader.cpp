// glTF reader: the default scene's primitives, checked and transformed, merged into one mesh.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include <Eigen/LU>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "io/gltf/gltf_metadata.hpp"
#include "io/gltf/gltf_model.hpp"
#include "io/gltf/gltf_scene.hpp"
#include "io/mapped_file.hpp"

namespace cloudforge {
namespace {

using io::detail::AccessorData;
using io::detail::gltf_fail;
using io::detail::MeshInstance;
using io::detail::scalar_type_of;

constexpr int kScalar[] = {1};
constexpr int kVec2[] = {2};
constexpr int kVec3[] = {3};
constexpr int kColor[] = {3, 4};
constexpr int kAnyWidth[] = {1, 2, 3, 4};

// An extra field gathered over the primitives; kept only when every primitive had it alike.
struct ExtraColumn {
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;
  std::vector<std::byte> bytes;
  std::size_t primitives = 0;
  bool conflict = false;
};

std::uint8_t color_byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

class SceneReader {
 public:
  SceneReader(const tinygltf::Model& model, std::string_view file, std::size_t budget,
              const Progress& progress)
      : model_(model), file_(file), accessors_(model, file, budget), progress_(progress) {}

  // `origin`: set when the caller wants one common pure translation kept apart (a cloud).
  GltfMesh read(Eigen::Vector3d* origin) {
    std::vector<MeshInstance> instances = io::detail::scene_instances(model_, file_);
    if (origin != nullptr) *origin = common_translation(instances);
    for (std::size_t k = 0; k < instances.size(); ++k) {
      progress_.check_cancelled();
      const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(instances[k].mesh)];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        add_primitive(
            mesh.primitives[p], instances[k].world,
            "mesh " + std::to_string(instances[k].mesh) + " primitive " + std::to_string(p));
      }
      progress_.update(static_cast<double>(k + 1) / static_cast<double>(instances.size()),
                       "reading glTF");
    }
    return finish();
  }

 private:
  // Every instance translated alike and nothing else: the translation becomes the origin.
  static Eigen::Vector3d common_translation(std::vector<MeshInstance>& instances) {
    if (instances.empty()) return Eigen::Vector3d::Zero();
    const Eigen::Matrix4d first = instances.front().world;
    for (const MeshInstance& m : instances) {
      if (m.world != first) return Eigen::Vector3d::Zero();
    }
    if (first.topLeftCorner<3, 3>() != Eigen::Matrix3d::Identity() ||
        first.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      return Eigen::Vector3d::Zero();
    }
    for (MeshInstance& m : instances) m.world = Eigen::Matrix4d::Identity();
    return first.col(3).head<3>();
  }

  AccessorData attribute(const tinygltf::Primitive& prim, const char* name,
                         std::span<const int> widths, const std::string& what) {
    return accessors_.read(prim.attributes.at(name), widths, what + " " + name);
  }

  void add_primitive(const tinygltf::Primitive& prim, const Eigen::Matrix4d& world,
                     const std::string& what) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode >= TINYGLTF_MODE_LINE && mode <= TINYGLTF_MODE_LINE_STRIP)
      return;  // no lines in a mesh
    if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
      gltf_fail(file_, what + ": unknown mode " + std::to_string(mode));
    if (!prim.attributes.contains("POSITION"))
      gltf_fail(file_, what + " has no POSITION attribute");
    const AccessorData positions = attribute(prim, "POSITION", kVec3, what);
    const std::size_t n = positions.count;
    auto same_count = [&](AccessorData d, const char* name) {
      if (d.count != n) {
        gltf_fail(file_, what + " " + name + " has " + std::to_string(d.count) +
                             " elements, POSITION " + std::to_string(n));
      }
      return d;  // moved out
    };
    // Vertices our writer split for their UVs map back to the vertex they were split from.
    std::vector<std::uint32_t> keep_index(n);
    for (std::size_t i = 0; i < n; ++i) keep_index[i] = static_cast<std::uint32_t>(i);
    std::vector<std::size_t> kept;
    if (prim.attributes.contains(io::detail::kSplitVertexAttribute)) {
      const AccessorData ids =
          same_count(attribute(prim, io::detail::kSplitVertexAttribute, kScalar, what),
                     io::detail::kSplitVertexAttribute);
      std::vector<std::uint32_t> compact(n, std::numeric_limits<std::uint32_t>::max());
      for (std::size_t i = 0; i < n; ++i) {
        const double id = ids.raw(i, 0);
        if (!(id >= 0.0 && id < static_cast<double>(n)) ||
            ids.raw(static_cast<std::size_t>(id), 0) != id) {
          gltf_fail(file_, what + " " + io::detail::kSplitVertexAttribute + " " +
                               std::to_string(i) + " does not name a kept vertex");
        }
        if (static_cast<std::size_t>(id) == i)
          compact[i] = static_cast<std::uint32_t>(kept.size()), kept.push_back(i);
      }
      for (std::size_t i = 0; i < n; ++i)
        keep_index[i] = compact[static_cast<std::size_t>(ids.raw(i, 0))];
    } else {
      kept.resize(n);
      for (std::size_t i = 0; i < n; ++i) kept[i] = i;
    }
    accessors_.charge(kept.size(), what);
    const std::size_t base = mesh_.vertices.size();
    if (base + kept.size() > std::numeric_limits<std::uint32_t>::max()) {
      gltf_fail(file_, "more than 2^32-1 vertices in all");
    }
    const bool identity = world == Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d linear = world.topLeftCorner<3, 3>();
    const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
    for (std::size_t i : kept) {
      Eigen::Vector3d p(positions.value(i, 0), positions.value(i, 1), positions.value(i, 2));
      if (!identity) p = linear * p + world.col(3).head<3>();
      mesh_.vertices.push_back(p.cast<float>());
    }
    // Normals.
    if (prim.attributes.contains("NORMAL")) {
      const AccessorData normals = same_count(attribute(prim, "NORMAL", kVec3, what), "NORMAL");
      for (std::size_t i : kept) {
        Eigen::Vector3d v(normals.value(i, 0), normals.value(i, 1), normals.value(i, 2));
        if (!identity) v = (normal_matrix * v).normalized();
        mesh_.vertex_normals.push_back(v.cast<float>());
      }
    } else {
      missing_normals_ = true;
      mesh_.vertex_normals.resize(mesh_.vertices.size(), Eigen::Vector3f::Constant(NAN));
    }
    if (prim.attributes.contains("COLOR_0")) {
      const AccessorData colors = same_count(attribute(prim, "COLOR_0", kColor, what), "COLOR_0");
      const bool bytes = colors.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
      for (std::size_t i : kept) {
        if (bytes) {  // exact, normalized or not
          mesh_.vertex_colors.push_back({static_cast<std::uint8_t>(colors.raw(i, 0)),
                                         static_cast<std::uint8_t>(colors.raw(i, 1)),
                                         static_cast<std::uint8_t>(colors.raw(i, 2))});
        } else {
          mesh_.vertex_colors.push_back({color_byte(colors.value(i, 0)),
                                         color_byte(colors.value(i, 1)),
                                         color_byte(colors.value(i, 2))});
        }
      }
    } else {
      missing_colors_ = true;
      mesh_.vertex_colors.resize(mesh_.vertices.size());
    }
    add_extras(prim, what, n, kept);
    if (mode == TINYGLTF_MODE_POINTS) return;
    add_triangles(prim, what, mode, n, keep_index, base, linear.determinant() < 0.0);
  }

  void add_extras(const tinygltf::Primitive& prim, const std::string& what, std::size_t n,
                  const std::vector<std::size_t>& kept) {
    for (const auto& [name, index] : prim.attributes) {
      if (name.size() < 2 || name[0] != '_' || name == io::detail::kSplitVertexAttribute) continue;
      const AccessorData d = accessors_.read(index, kAnyWidth, what + " " + name);
      if (d.count != n)
        gltf_fail(file_, what + " " + name + " does not have one element per vertex");
      const std::string field = name.substr(1);
      const bool is_new = !extras_.contains(field);
      ExtraColumn& column = extras_[field];
      const ScalarType type = *scalar_type_of(d.component_type);
      if (is_new) {
        column.type = type;
        column.count = static_cast<std::size_t>(d.components);
        column.conflict = primitives_ > 0;  // earlier primitives lack it
      } else if (column.type != type || column.count != static_cast<std::size_t>(d.components)) {
        column.conflict = true;
      }
      ++column.primitives;
      const std::size_t element = d.component_size() * static_cast<std::size_t>(d.components);
      for (std::size_t i : kept) {
        column.bytes.insert(column.bytes.end(),
                            d.packed.begin() + static_cast<std::ptrdiff_t>(i * element),
                            d.packed.begin() + static_cast<std::ptrdiff_t>((i + 1) * element));
      }
    }
    ++primitives_;
  }

  void add_triangles(const tinygltf::Primitive& prim, const std::string& what, int mode,
                     std::size_t n, const std::vector<std::uint32_t>& keep_index, std::size_t base,
                     bool mirrored) {
    std::vector<std::uint32_t> indices;
    if (prim.indices >= 0) {
      const AccessorData d = accessors_.read(prim.indices, kScalar, what + " indices");
      if (d.component_type == TINYGLTF_COMPONENT_TYPE_BYTE ||
          d.component_type == TINYGLTF_COMPONENT_TYPE_SHORT ||
          d.component_type == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        gltf_fail(file_, what + " indices must be unsigned byte, short or int");
      }
      indices.resize(d.count);
      for (std::size_t k = 0; k < d.count; ++k) {
        const double v = d.raw(k, 0);
        if (v >= static_cast<double>(n)) {
          gltf_fail(file_, what + " index " + std::to_string(static_cast<std::uint64_t>(v)) +
                               " (entry " + std::to_string(k) + ") is not below its vertex count " +
                               std::to_string(n));
        }
        indices[k] = static_cast<std::uint32_t>(v);
      }
    } else {
      indices.resize(n);
      for (std::size_t k = 0; k < n; ++k) indices[k] = static_cast<std::uint32_t>(k);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0) {
      gltf_fail(file_, what + ": " + std::to_string(indices.size()) +
                           " triangle indices, not a multiple of 3");
    }
    const AccessorData uvs = prim.attributes.contains("TEXCOORD_0")
                                 ? attribute(prim, "TEXCOORD_0", kVec2, what)
                                 : AccessorData{};
    const bool has_uvs = prim.attributes.contains("TEXCOORD_0");
    if (has_uvs && uvs.count != n)
      gltf_fail(file_, what + " TEXCOORD_0 does not have one element per vertex");
    missing_uvs_ = missing_uvs_ || !has_uvs;
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, bool strip) {
      if (strip && (a == b || b == c || a == c)) return;  // a strip's or fan's restart
      if (mirrored) std::swap(b, c);
      std::array<std::uint32_t, 3> corners{a, b, c};
      Triangle t;
      for (int k = 0; k < 3; ++k) {
        t[k] = static_cast<std::uint32_t>(base + keep_index[corners[k]]);
        // glTF's v runs down the image, ours (OBJ, PLY) up.
        mesh_.triangle_uvs.push_back(
            has_uvs ? Eigen::Vector2f(static_cast<float>(uvs.value(corners[k], 0)),
                                      1.0f - static_cast<float>(uvs.value(corners[k], 1)))
                    : Eigen::Vector2f::Constant(NAN));
      }
      mesh_.triangles.push_back(t);
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (std::size_t k = 0; k + 2 < indices.size(); k += 3)
        emit(indices[k], indices[k + 1], indices[k + 2], false);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t k = 0; k + 2 < indices.size(); ++k) {
        if (k % 2 == 0)
          emit(indices[k], indices[k + 1], indices[k + 2], true);
        else
          emit(indices[k + 1], indices[k], indices[k + 2], true);
      }
    } else {
      for (std::size_t k = 1; k + 1 < indices.size(); ++k)
        emit(indices[0], indices[k], indices[k + 1], true);
    }
  }

  GltfMesh finish() {
    if (missing_normals_) mesh_.vertex_normals.clear();
    if (missing_colors_) mesh_.vertex_colors.clear();
    if (missing_uvs_) mesh_.triangle_uvs.clear();
    // The writer's field order, then the others by name.
    std::vector<std::string> order = io::detail::written_field_order(model_);
    for (const auto& [name, column] : extras_) {
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    }
    for (const std::string& name : order) {
      auto it = extras_.find(name);
      if (it == extras_.end() || it->second.conflict || it->second.primitives != primitives_)
        continue;
      Attribute& a = mesh_.vertex_extra.add(name, it->second.type, it->second.count, 0);
      a.bytes = std::move(it->second.bytes);
    }
    GltfMesh out{std::move(mesh_), io::detail::base_color_texture(model_, accessors_, file_)};
    return out;
  }

  const tinygltf::Model& model_;
  std::string_view file_;
  io::detail::AccessorReader accessors_;
  const Progress& progress_;
  TriangleMesh mesh_;
  std::map<std::string, ExtraColumn> extras_;
  std::size_t primitives_ = 0;  // primitives with vertices so far
  bool missing_normals_ = false, missing_colors_ = false, missing_uvs_ = false;
};

GltfMesh parse(std::span<const std::byte> bytes, std::string_view name, const std::string& base_dir,
               FileDescription* description, const ReadOptions& options, Eigen::Vector3d* origin) {
  const tinygltf::Model model = io::detail::load_gltf_model(bytes, name, base_dir);
  std::size_t buffered = bytes.size();
  for (const tinygltf::Buffer& b : model.buffers) buffered += b.data.size();
  SceneReader reader(model, name, 4 * buffered + (std::size_t{1} << 20), options.progress);
  GltfMesh out = reader.read(origin);
  if (description != nullptr) io::detail::describe_gltf(model, bytes, out.mesh, *description);
  return out;
}

std::string folder_of(const std::string& path) {
  std::error_code ec;
  const auto folder = std::filesystem::canonical(std::filesystem::absolute(path).parent_path(), ec);
  return ec ? std::string() : folder.string();
}

PointCloud as_cloud(GltfMesh&& read, const Eigen::Vector3d& origin) {
  PointCloud cloud = std::move(read.mesh).to_point_cloud();
  const Attribute* intensity = cloud.extra.find("intensity");
  if (intensity != nullptr && intensity->type == ScalarType::Float32 && intensity->count == 1) {
    const auto values = intensity->as<float>();
    cloud.intensity.assign(values.begin(), values.end());
    cloud.extra.remove("intensity");
  }
  cloud.origin = origin;
  return cloud;
}

}  // namespace

GltfMesh parse_gltf(std::span<const std::byte> bytes, std::string_view name,
                    FileDescription* description, const ReadOptions& options) {
  return parse(bytes, name, {}, description, options, nullptr);
}

GltfMesh read_gltf(const std::string& path, FileDescription* description,
                   const ReadOptions& options) {
  const io::detail::MappedFile file(path);
  return parse(file.bytes(), path, folder_of(path), description, options, nullptr);
}

PointCloud parse_gltf_cloud(std::span<const std::byte> bytes, std::string_view name,
                            FileDescription* description, const ReadOptions& options) {
  Eigen::Vector3d origin;
  return as_cloud(parse(bytes, name, {}, description, options, &origin), origin);
}

PointCloud read_gltf_cloud(const std::string& path, FileDescription* description,
                           const ReadOptions& options) {
  const io::detail::MappedFile file(path);
  Eigen::Vector3d origin;
  return as_cloud(parse(file.bytes(), path, folder_of(path), description, options, &origin),
                  origin);
}

}  // namespace cloudforge
