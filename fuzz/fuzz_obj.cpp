// libFuzzer entry: any bytes must give a result or an IoError, never a crash or a leak.
#include <cstddef>
#include <cstdint>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cloudforge::parse_obj(std::as_bytes(std::span(data, size)), "fuzz.obj");
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
