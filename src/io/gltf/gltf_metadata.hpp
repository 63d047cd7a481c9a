#pragma once
// What a glTF file says besides its geometry (internal to io/gltf): component types as field
// types, the writer's field order, the base-colour texture, the file description.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/scalar_type.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "io/gltf/gltf_model.hpp"

namespace cloudforge::io::detail {

// The field type of a glTF component type; nullopt for one glTF does not have.
std::optional<ScalarType> scalar_type_of(int component_type);

// The extra fields' names in the order our writer had them (empty for other files).
std::vector<std::string> written_field_order(const tinygltf::Model& model);

// The base-colour image of the first primitive whose material has one; nullopt when none or
// when it is an external image that was not read. Throws IoError for a dangling index.
std::optional<GltfTexture> base_color_texture(const tinygltf::Model& model,
                                              const AccessorReader& accessors,
                                              std::string_view file);

void describe_gltf(const tinygltf::Model& model, std::span<const std::byte> bytes,
                   const TriangleMesh& mesh, FileDescription& d);

}  // namespace cloudforge::io::detail
