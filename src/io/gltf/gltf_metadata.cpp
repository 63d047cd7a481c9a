#include "io/gltf/gltf_metadata.hpp"

#include <algorithm>
#include <cstring>

#include "io/gltf/gltf_scene.hpp"

namespace cloudforge::io::detail {

std::optional<ScalarType> scalar_type_of(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return ScalarType::Int8;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return ScalarType::UInt8;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return ScalarType::Int16;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return ScalarType::UInt16;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return ScalarType::UInt32;
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return ScalarType::Float32;
    default:
      return std::nullopt;
  }
}

std::vector<std::string> written_field_order(const tinygltf::Model& model) {
  std::vector<std::string> order;
  if (model.meshes.empty() || model.meshes[0].primitives.empty()) return order;
  const tinygltf::Value& extras = model.meshes[0].primitives[0].extras;
  if (!extras.IsObject() || !extras.Has(kFieldOrderKey)) return order;
  const tinygltf::Value& list = extras.Get(kFieldOrderKey);
  if (!list.IsArray()) return order;
  for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
    if (list.Get(static_cast<int>(i)).IsString())
      order.push_back(list.Get(static_cast<int>(i)).Get<std::string>());
  }
  return order;
}

std::optional<GltfTexture> base_color_texture(const tinygltf::Model& model,
                                              const AccessorReader& accessors,
                                              std::string_view file) {
  for (const tinygltf::Mesh& mesh : model.meshes) {
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      if (prim.material < 0) continue;
      const std::string what = "material " + std::to_string(prim.material);
      if (static_cast<std::size_t>(prim.material) >= model.materials.size())
        gltf_fail(file, what + " does not exist");
      const int t = model.materials[static_cast<std::size_t>(prim.material)]
                        .pbrMetallicRoughness.baseColorTexture.index;
      if (t < 0) continue;
      if (static_cast<std::size_t>(t) >= model.textures.size())
        gltf_fail(file, what + ": texture " + std::to_string(t) + " does not exist");
      const int s = model.textures[static_cast<std::size_t>(t)].source;
      if (s < 0 || static_cast<std::size_t>(s) >= model.images.size()) {
        gltf_fail(file, "texture " + std::to_string(t) + ": image " + std::to_string(s) +
                            " does not exist");
      }
      const tinygltf::Image& image = model.images[static_cast<std::size_t>(s)];
      GltfTexture out{image.mimeType, {}};
      if (image.bufferView >= 0) {
        const auto bytes = accessors.view_bytes(image.bufferView, "image " + std::to_string(s));
        out.bytes.assign(bytes.begin(), bytes.end());
      } else {
        const auto* p = reinterpret_cast<const std::byte*>(image.image.data());
        out.bytes.assign(p, p + image.image.size());
      }
      if (out.bytes.empty()) return std::nullopt;  // an external image we would not read
      return out;
    }
  }
  return std::nullopt;
}

void describe_gltf(const tinygltf::Model& model, std::span<const std::byte> bytes,
                   const TriangleMesh& mesh, FileDescription& d) {
  d = {};
  d.format = FileFormat::Gltf;
  d.encoding = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0 ? Encoding::Binary
                                                                              : Encoding::Ascii;
  d.version = model.asset.version;
  d.points = mesh.vertices.size();
  d.faces = mesh.triangles.size();
  if (!model.asset.generator.empty()) d.comments.push_back("generator: " + model.asset.generator);
  if (!model.meshes.empty() && !model.meshes[0].primitives.empty()) {
    for (const auto& [name, index] : model.meshes[0].primitives[0].attributes) {
      if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) continue;
      const auto& a = model.accessors[static_cast<std::size_t>(index)];
      d.fields.push_back(
          {name, scalar_type_of(a.componentType).value_or(ScalarType::Float32),
           static_cast<std::size_t>(std::max(1, tinygltf::GetNumComponentsInType(a.type)))});
    }
  }
}

}  // namespace cloudforge::io::detail
