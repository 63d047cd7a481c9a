// Texture images for the glTF writer: read as they are, their type from the magic bytes.
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "io/mapped_file.hpp"

namespace cloudforge {

GltfTexture read_texture_file(const std::string& path) {
  const io::detail::MappedFile file(path);
  const std::span<const std::byte> bytes = file.bytes();
  auto starts_with = [&](const char* magic, std::size_t size) {
    return bytes.size() >= size && std::memcmp(bytes.data(), magic, size) == 0;
  };
  GltfTexture texture;
  if (starts_with("\x89PNG\r\n\x1a\n", 8)) {
    texture.mime_type = "image/png";
  } else if (starts_with("\xff\xd8\xff", 3)) {
    texture.mime_type = "image/jpeg";
  } else {
    throw IoError(path, "not a PNG or JPEG image (glTF textures are one of the two)");
  }
  texture.bytes.assign(bytes.begin(), bytes.end());
  return texture;
}

}  // namespace cloudforge
