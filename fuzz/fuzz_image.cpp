// libFuzzer entry: any bytes must give an image or an IoError, never a crash, a leak or a print.
// A 2^22-pixel ceiling keeps each run fast; the size checks are the same as for the default.
#include <cstddef>
#include <cstdint>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cloudforge::parse_image(std::as_bytes(std::span(data, size)), "fuzz.image",
                                  {.max_pixels = std::uint64_t{1} << 22});
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
