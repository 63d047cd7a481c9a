// libFuzzer entry: any bytes, read as a JSON pose file and as a 4x4 text pose file, must give
// poses or an Error, never a crash or a leak.
#include <cstddef>
#include <cstdint>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  try {
    (void)cloudforge::parse_pose_json(bytes, "fuzz.json");
  } catch (const cloudforge::Error&) {
  }
  try {
    (void)cloudforge::parse_pose_text(bytes, "fuzz.txt");
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
