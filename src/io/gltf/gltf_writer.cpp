// glTF writer: one buffer, one mesh of one primitive, one node; GLB or JSON with the buffer as a
// base64 data URI, serialized by tinygltf into memory and written atomically.
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <unordered_map>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "io/atomic_file.hpp"
#include "io/gltf/gltf_model.hpp"
#include "io/gltf/gltf_scene.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

// The mesh as glTF vertices: UV seams split (vertex i of the mesh stays vertex i; the copies
// follow, each naming the vertex it came from).
struct SplitMesh {
  std::vector<std::uint32_t> source;  // per output vertex: the mesh vertex
  std::vector<Eigen::Vector2f> uvs;   // per output vertex, when the mesh has UVs
  std::vector<Triangle> triangles;
};

std::uint64_t uv_bits(const Eigen::Vector2f& uv) {
  return (std::uint64_t{std::bit_cast<std::uint32_t>(uv.x())} << 32) |
         std::bit_cast<std::uint32_t>(uv.y());
}

SplitMesh split_for_uvs(const TriangleMesh& mesh) {
  SplitMesh out;
  const std::size_t n = mesh.vertices.size();
  out.source.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.source[i] = static_cast<std::uint32_t>(i);
  out.triangles = mesh.triangles;
  if (mesh.triangle_uvs.empty() || mesh.triangles.empty()) return out;
  out.uvs.assign(n, Eigen::Vector2f::Zero());
  std::vector<bool> assigned(n, false);
  std::vector<std::unordered_map<std::uint64_t, std::uint32_t>> per_vertex;  // uv -> copy
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = mesh.triangles[t][c];
      const Eigen::Vector2f& uv = mesh.triangle_uvs[3 * t + c];
      if (!assigned[v]) {
        assigned[v] = true, out.uvs[v] = uv;
        continue;
      }
      if (uv_bits(uv) == uv_bits(out.uvs[v])) continue;
      if (per_vertex.empty()) per_vertex.resize(n);
      auto [it, added] =
          per_vertex[v].try_emplace(uv_bits(uv), static_cast<std::uint32_t>(out.source.size()));
      if (added) out.source.push_back(v), out.uvs.push_back(uv);
      out.triangles[t][c] = it->second;
    }
  }
  return out;
}

// Appends views and accessors to buffer 0, each view 4-byte aligned as glTF requires.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.resize(1); }

  int view(const void* bytes, std::size_t size, int target) {
    std::vector<unsigned char>& data = model_.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = data.size();
    v.byteLength = size;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  template <typename T>
  int accessor(const std::vector<T>& values, int component_type, int type, std::size_t count,
               bool normalized = false, int target = TINYGLTF_TARGET_ARRAY_BUFFER) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(T), target);
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.normalized = normalized;
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }
  tinygltf::Accessor& last() { return model_.accessors.back(); }

 private:
  tinygltf::Model& model_;
};

int vec_type(std::size_t components) {
  constexpr int kTypes[] = {TINYGLTF_TYPE_SCALAR, TINYGLTF_TYPE_VEC2, TINYGLTF_TYPE_VEC3,
                            TINYGLTF_TYPE_VEC4};
  return kTypes[components - 1];
}

// glTF's component type for a field type, or 0 when it has none (the field goes as float).
int component_type_of(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
      return TINYGLTF_COMPONENT_TYPE_BYTE;
    case ScalarType::UInt8:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    case ScalarType::Int16:
      return TINYGLTF_COMPONENT_TYPE_SHORT;
    case ScalarType::UInt16:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    case ScalarType::UInt32:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    case ScalarType::Float32:
      return TINYGLTF_COMPONENT_TYPE_FLOAT;
    default:
      return 0;
  }
}

void note(const GltfWriteOptions& options, const std::string& text) {
  if (options.notes) options.notes(text);
}

void add_extras(const std::string& path, const TriangleMesh& mesh, const SplitMesh& split,
                BufferBuilder& buffers, tinygltf::Primitive& prim,
                const GltfWriteOptions& options) {
  tinygltf::Value::Array order;
  for (const auto& [name, a] : mesh.vertex_extra) {
    const std::string semantic = "_" + name;
    if (a.count < 1 || a.count > 4 || semantic == io::detail::kSplitVertexAttribute) {
      note(options,
           path + ": glTF attributes hold 1 to 4 values; the field " + name + " is not written");
      continue;
    }
    const std::size_t stride = a.element_stride();
    int type = component_type_of(a.type);
    std::vector<std::byte> bytes;
    if (type != 0) {
      bytes.resize(split.source.size() * stride);
      for (std::size_t i = 0; i < split.source.size(); ++i) {
        std::memcpy(bytes.data() + i * stride, a.bytes.data() + split.source[i] * stride, stride);
      }
    } else {
      note(options, path + ": glTF has no " + std::string(scalar_name(a.type)) + "; the field " +
                        name + " is written as float");
      type = TINYGLTF_COMPONENT_TYPE_FLOAT;
      bytes.resize(split.source.size() * a.count * sizeof(float));
      for (std::size_t i = 0; i < split.source.size(); ++i) {
        for (std::size_t c = 0; c < a.count; ++c) {
          const auto v = static_cast<float>(a.get(split.source[i], c));
          std::memcpy(bytes.data() + (i * a.count + c) * sizeof(float), &v, sizeof(float));
        }
      }
    }
    prim.attributes[semantic] =
        buffers.accessor(bytes, type, vec_type(a.count), split.source.size());
    order.emplace_back(name);
  }
  // tinygltf keeps attributes sorted by name: the field order goes beside them.
  if (order.size() > 1) {
    tinygltf::Value::Object extras;
    extras[io::detail::kFieldOrderKey] = tinygltf::Value(std::move(order));
    prim.extras = tinygltf::Value(std::move(extras));
  }
}

template <typename T>
int add_indices(const std::vector<Triangle>& triangles, BufferBuilder& buffers,
                int component_type) {
  std::vector<T> indices;
  indices.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    for (std::uint32_t v : t) indices.push_back(static_cast<T>(v));
  }
  return buffers.accessor(indices, component_type, TINYGLTF_TYPE_SCALAR, indices.size(), false,
                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
}

void add_texture(const GltfTexture& texture, BufferBuilder& buffers, tinygltf::Model& model,
                 tinygltf::Primitive& prim) {
  tinygltf::Image image;
  image.mimeType = texture.mime_type;
  image.bufferView = buffers.view(texture.bytes.data(), texture.bytes.size(), 0);
  model.images.push_back(image);
  model.samplers.emplace_back();
  tinygltf::Texture t;
  t.source = 0;
  t.sampler = 0;
  model.textures.push_back(t);
  tinygltf::Material material;
  material.pbrMetallicRoughness.baseColorTexture.index = 0;
  material.pbrMetallicRoughness.metallicFactor = 0.0;  // a scan's colours, not a metal
  model.materials.push_back(material);
  prim.material = 0;
}

void add_primitive(const std::string& path, const TriangleMesh& mesh, tinygltf::Model& model,
                   const GltfWriteOptions& options) {
  const SplitMesh split = split_for_uvs(mesh);
  const std::size_t n = split.source.size();
  BufferBuilder buffers(model);
  tinygltf::Primitive prim;
  std::vector<float> values;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (std::uint32_t s : split.source) {
    const Eigen::Vector3f& p = mesh.vertices[s];
    values.insert(values.end(), {p.x(), p.y(), p.z()});
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  prim.attributes["POSITION"] =
      buffers.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  buffers.last().minValues = {lo.x(), lo.y(), lo.z()};
  buffers.last().maxValues = {hi.x(), hi.y(), hi.z()};
  if (!mesh.vertex_normals.empty()) {
    values.clear();
    for (std::uint32_t s : split.source) {
      const Eigen::Vector3f& v = mesh.vertex_normals[s];
      values.insert(values.end(), {v.x(), v.y(), v.z()});
    }
    prim.attributes["NORMAL"] =
        buffers.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  }
  if (!mesh.vertex_colors.empty()) {
    std::vector<std::uint8_t> rgb;
    for (std::uint32_t s : split.source) {
      const Rgb8 c = mesh.vertex_colors[s];
      rgb.insert(rgb.end(), {c.r, c.g, c.b, 0});  // padded: vertex attributes are 4-byte aligned
    }
    const int view = buffers.view(rgb.data(), rgb.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    model.bufferViews[static_cast<std::size_t>(view)].byteStride = 4;
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = n;
    a.normalized = true;
    model.accessors.push_back(a);
    prim.attributes["COLOR_0"] = static_cast<int>(model.accessors.size() - 1);
  }
  if (!split.uvs.empty()) {
    values.clear();
    for (const Eigen::Vector2f& uv : split.uvs)
      values.insert(values.end(), {uv.x(), 1.0f - uv.y()});
    prim.attributes["TEXCOORD_0"] =
        buffers.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
  }
  if (n > mesh.vertices.size()) {
    prim.attributes[io::detail::kSplitVertexAttribute] = buffers.accessor(
        split.source, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, n);
  }
  add_extras(path, mesh, split, buffers, prim, options);
  if (split.triangles.empty()) {
    prim.mode = TINYGLTF_MODE_POINTS;
  } else {
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    // 65535 is the primitive-restart value glTF forbids as an index.
    prim.indices = n < 65535 ? add_indices<std::uint16_t>(split.triangles, buffers,
                                                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
                             : add_indices<std::uint32_t>(split.triangles, buffers,
                                                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  }
  if (options.texture) {
    if (split.uvs.empty()) {
      note(options, path + ": the mesh has no UVs; the texture is not written");
    } else {
      add_texture(*options.texture, buffers, model, prim);
    }
  }
  model.meshes.emplace_back().primitives.push_back(std::move(prim));
}

void write_model(const std::string& path, const TriangleMesh& mesh, const Eigen::Vector3d& origin,
                 const GltfWriteOptions& options) {
  const std::string ext = io::detail::lowercase(std::filesystem::path(path).extension().string());
  const Encoding encoding =
      options.encoding.value_or(ext == ".gltf" ? Encoding::Ascii : Encoding::Binary);
  if (encoding != Encoding::Ascii && encoding != Encoding::Binary) {
    throw InvalidArgument("encoding",
                          std::string(encoding_name(encoding)) +
                              " is not available for glTF (ascii: .gltf, binary: .glb)");
  }
  if (options.texture && options.texture->mime_type != "image/png" &&
      options.texture->mime_type != "image/jpeg") {
    throw InvalidArgument("texture", "mime type must be image/png or image/jpeg, not '" +
                                         options.texture->mime_type + "'");
  }
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "cloudforge";
  if (!mesh.vertices.empty()) {  // else no scene: tinygltf writes an empty one as null
    model.scenes.emplace_back();
    model.defaultScene = 0;
    add_primitive(path, mesh, model, options);
    tinygltf::Node node;
    node.mesh = 0;
    if ((origin.array() != 0.0).any()) node.translation = {origin.x(), origin.y(), origin.z()};
    model.nodes.push_back(node);
    model.scenes[0].nodes.push_back(0);
  }
  options.progress.check_cancelled();
  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, encoding == Encoding::Binary)) {
    throw IoError(path, "tinygltf could not serialize the model");
  }
  io::detail::AtomicFile file(path, {.force = options.force});
  file.write(stream.view());
  file.commit();
}

}  // namespace

void write_gltf(const std::string& path, const TriangleMesh& mesh,
                const GltfWriteOptions& options) {
  mesh.validate();
  std::vector<char> referenced(mesh.vertices.size(), 0);
  for (const Triangle& t : mesh.triangles) {
    for (const std::uint32_t v : t) referenced[v] = 1;
  }
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (mesh.vertices[i].allFinite()) {
      finite.push_back(i);
    } else if (referenced[i]) {
      throw InvalidArgument(
          "vertices", "vertex " + std::to_string(i) +
                          " is not finite; glTF positions must be (their min/max bound them)");
    }
  }
  if (finite.size() == mesh.vertices.size()) {
    write_model(path, mesh, Eigen::Vector3d::Zero(), options);
    return;
  }
  // Unreferenced non-finite vertices (a reconstruction keeps the cloud's NaN points as vertices)
  // are left out, the faces renumbered.
  note(options, path + ": " + std::to_string(mesh.vertices.size() - finite.size()) +
                    " unused vertices with non-finite coordinates are not written (glTF has none)");
  PointCloud kept = mesh.to_point_cloud().select(finite);
  std::vector<std::uint32_t> renumbered(mesh.vertices.size(), 0);
  for (std::size_t k = 0; k < finite.size(); ++k) {
    renumbered[finite[k]] = static_cast<std::uint32_t>(k);
  }
  TriangleMesh compact;
  compact.vertices = std::move(kept.points);
  compact.vertex_normals = std::move(kept.normals);
  compact.vertex_colors = std::move(kept.colors);
  compact.vertex_extra = std::move(kept.extra);
  compact.triangle_uvs = mesh.triangle_uvs;
  compact.triangles.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    compact.triangles.push_back({renumbered[t[0]], renumbered[t[1]], renumbered[t[2]]});
  }
  write_model(path, compact, Eigen::Vector3d::Zero(), options);
}

void write_gltf(const std::string& path, const PointCloud& cloud, const GltfWriteOptions& options) {
  cloud.validate();
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite()) finite.push_back(i);
  }
  if (finite.size() < cloud.size()) {
    note(options, path + ": " + std::to_string(cloud.size() - finite.size()) +
                      " points with non-finite coordinates are not written (glTF has none)");
  }
  PointCloud kept = cloud.select(finite);
  TriangleMesh mesh;
  mesh.vertices = std::move(kept.points);
  mesh.vertex_normals = std::move(kept.normals);
  mesh.vertex_colors = std::move(kept.colors);
  mesh.vertex_extra = std::move(kept.extra);
  if (!kept.intensity.empty()) {
    if (mesh.vertex_extra.contains("intensity")) {
      note(
          options,
          path + ": the cloud has intensity and a field named intensity; the field is not written");
    }
    Attribute& a =
        mesh.vertex_extra.add("intensity", ScalarType::Float32, 1, kept.intensity.size());
    std::memcpy(a.bytes.data(), kept.intensity.data(), a.bytes.size());
  }
  write_model(path, mesh, cloud.origin, options);
}

}  // namespace cloudforge
