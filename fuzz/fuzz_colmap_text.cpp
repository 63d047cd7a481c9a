// libFuzzer entry: any bytes, cut at the first two NUL bytes into cameras.txt, images.txt and
// points3D.txt (colmap_text_fuzz_input.hpp), must give a consistent COLMAP model or an IoError,
// never a crash, a leak or another exception.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cloudforge/core/error.hpp"
#include "colmap_text_fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cloudforge::parse_colmap_fuzz_input(
        std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const cloudforge::IoError&) {
  }
  return 0;
}
