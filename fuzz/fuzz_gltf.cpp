// libFuzzer entry: any bytes (GLB or glTF JSON) must give a mesh or an IoError, never a crash,
// a leak or a huge allocation; the cloud path (origin detection) runs too.
#include <cstddef>
#include <cstdint>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  try {
    (void)cloudforge::parse_gltf(bytes, "fuzz.glb");
  } catch (const cloudforge::Error&) {
  }
  try {
    (void)cloudforge::parse_gltf_cloud(bytes, "fuzz.gltf");
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
